#include "common/random_trees.hpp"

#include <random>
#include <stdexcept>

namespace procspace::test {

RandomTree random_binary_tree(size_t n, uint64_t seed, double min_length, double max_length) {
  if (n < 3) throw std::invalid_argument("random_binary_tree needs n >= 3");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> length(min_length, max_length);
  RandomTree t;
  t.n_leaves = n;
  t.adjacency.assign(2 * n - 2, {});
  t.lengths.assign(2 * n - 2, {});
  std::vector<std::pair<int, int>> edges;
  const auto link = [&](int u, int v) {
    const double l = length(rng);
    t.adjacency[size_t(u)].push_back(v), t.lengths[size_t(u)].push_back(l);
    t.adjacency[size_t(v)].push_back(u), t.lengths[size_t(v)].push_back(l);
    edges.emplace_back(u, v);
  };
  const auto unlink = [&](int u, int v) {
    for (int side = 0; side < 2; ++side) {
      auto& adj = t.adjacency[size_t(u)];
      for (size_t k = 0; k < adj.size(); ++k)
        if (adj[k] == v) {
          adj.erase(adj.begin() + std::ptrdiff_t(k));
          t.lengths[size_t(u)].erase(t.lengths[size_t(u)].begin() + std::ptrdiff_t(k));
          break;
        }
      std::swap(u, v);
    }
  };
  int next_internal = int(n);
  const int center = next_internal++;
  for (int leaf = 0; leaf < 3; ++leaf) link(center, leaf);
  for (int leaf = 3; leaf < int(n); ++leaf) {
    const size_t e = std::uniform_int_distribution<size_t>(0, edges.size() - 1)(rng);
    const auto [u, v] = edges[e];
    edges.erase(edges.begin() + std::ptrdiff_t(e));
    unlink(u, v);
    const int mid = next_internal++;
    link(u, mid);
    link(mid, v);
    link(mid, leaf);
  }
  return t;
}

std::vector<double> tree_metric(const RandomTree& t) {
  const size_t n = t.n_leaves;
  std::vector<double> d(n * n, 0.0);
  for (size_t s = 0; s < n; ++s) {
    std::vector<double> dist(t.adjacency.size(), -1.0);
    std::vector<int> stack{int(s)};
    dist[s] = 0.0;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (size_t k = 0; k < t.adjacency[size_t(v)].size(); ++k) {
        const int u = t.adjacency[size_t(v)][k];
        if (dist[size_t(u)] < 0.0)
          dist[size_t(u)] = dist[size_t(v)] + t.lengths[size_t(v)][k], stack.push_back(u);
      }
    }
    for (size_t j = 0; j < n; ++j) d[s * n + j] = dist[j];
  }
  return d;
}

Eigen::MatrixXf tree_metric_matrix(const RandomTree& tree) {
  const std::vector<double> d = tree_metric(tree);
  const auto n = Eigen::Index(tree.n_leaves);
  Eigen::MatrixXf m(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) m(i, j) = float(d[size_t(i * n + j)]);
  return m;
}

}  // namespace procspace::test
