// Report tables of the C-tree on known trees and distances (markdown, to stdout):
//   ctree_report quartet-sweep  docs/BENCHMARKS.md "## C-tree": quartet count against recovery and time
//   ctree_report tree-shape     docs/RESULTS.md "## Sampling (issue 4)": C-tree depth and quartet margins on
//                               tree metrics, uniform points and (PROCSPACE_FEATURES_NPY=features.npy,
//                               chi-square) real features
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>
#include <string>

#include "common/random_trees.hpp"
#include "common/robinson_foulds.hpp"
#include "procspace/features/shape_context.hpp"
#include "procspace/models/npy.hpp"
#include "procspace/sampling/ctree.hpp"
#include "procspace/sampling/qmc.hpp"

namespace procspace {
namespace {

// Random binary trees, edge lengths U[0.1, 1], noise-free tree metric, 4 seeds each; "mean s" is quartet
// sampling + QMC, wall.
void quartet_sweep() {
  std::printf("| n | per_taxon_log2 | quartets | exact (of 4) | mean normalized RF | mean s |\n");
  for (size_t n : {200, 500, 1000})
    for (double per_taxon_log2 : {3.0, 6.0, 12.0, 24.0}) {
      size_t exact = 0, count = 0;
      double rf = 0.0, seconds = 0.0;
      for (uint64_t seed : {4, 5, 6, 7}) {
        const test::RandomTree truth = test::random_binary_tree(n, seed);
        const Eigen::MatrixXf d = test::tree_metric_matrix(truth);
        const auto start = std::chrono::steady_clock::now();
        const std::vector<Quartet> quartets =
            sample_quartets(d, {.per_taxon_log2 = per_taxon_log2, .seed = seed});
        const UnrootedTree tree = quartets_maxcut(n, quartets);
        seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const double r = test::normalized_robinson_foulds(tree.adjacency, truth.adjacency, n);
        exact += r == 0.0;
        rf += r;
        count = quartets.size();
      }
      std::printf("| %zu | %g | %zu | %zu | %.4f | %.2f |\n", n, per_taxon_log2, count, exact, rf / 4.0,
                  seconds / 4.0);
    }
}

void tree_shape() {
  constexpr size_t kN = 1000;
  constexpr auto kSize = static_cast<Eigen::Index>(kN);
  const auto report = [](const std::string& name, const Eigen::MatrixXf& d) {
    const std::vector<int> depth = leaf_depths(build_ctree(d).tree);
    const double mean = std::accumulate(depth.begin(), depth.end(), 0.0) / double(depth.size());
    std::mt19937_64 rng(3);
    std::vector<double> margins;
    const auto n = uint64_t(d.rows());
    for (int k = 0; k < 20000; ++k) {
      const int t[4] = {int(rng() % n), int(rng() % n), int(rng() % n), int(rng() % n)};
      if (t[0] == t[1] || t[0] == t[2] || t[0] == t[3] || t[1] == t[2] || t[1] == t[3] || t[2] == t[3])
        continue;
      margins.push_back(four_point_quartet(t[0], t[1], t[2], t[3], d).weight);
    }
    std::nth_element(margins.begin(), margins.begin() + std::ptrdiff_t(margins.size() / 2), margins.end());
    std::printf("| %s | %lld | %.1f | %d | %.2f |\n", name.c_str(), static_cast<long long>(d.rows()), mean,
                *std::max_element(depth.begin(), depth.end()), margins[margins.size() / 2]);
  };
  std::printf("| distances | n | mean depth | max depth | median quartet margin |\n");
  report("random binary tree metric", test::tree_metric_matrix(test::random_binary_tree(kN, 4)));
  for (int dim : {1, 2, 8}) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> u;
    Eigen::MatrixXf x(kSize, dim);
    for (Eigen::Index i = 0; i < x.size(); ++i) x(i) = u(rng);
    Eigen::MatrixXf d(kSize, kSize);
    for (Eigen::Index i = 0; i < d.rows(); ++i)
      for (Eigen::Index j = 0; j < d.cols(); ++j) d(i, j) = (x.row(i) - x.row(j)).norm();
    report("uniform points in [0,1]^" + std::to_string(dim), d);
  }
  if (const char* path = std::getenv("PROCSPACE_FEATURES_NPY")) {
    const NpyArray f = read_npy(path);
    const size_t n = std::min(kN, f.rows);
    const auto row = [&](size_t i) {
      return std::vector<float>(f.data.begin() + std::ptrdiff_t(i * f.cols),
                                f.data.begin() + std::ptrdiff_t((i + 1) * f.cols));
    };
    Eigen::MatrixXf d(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    for (size_t i = 0; i < n; ++i)
      for (size_t j = 0; j < n; ++j)
        d(Eigen::Index(i), Eigen::Index(j)) = chi_square_distance(row(i), row(j));
    report(path, d);
  }
}

}  // namespace
}  // namespace procspace

int main(int argc, char** argv) {
  const std::string table = argc == 2 ? argv[1] : "";
  if (table == "quartet-sweep") {
    procspace::quartet_sweep();
  } else if (table == "tree-shape") {
    procspace::tree_shape();
  } else {
    std::fprintf(stderr, "usage: ctree_report quartet-sweep|tree-shape\n");
    return 2;
  }
  return 0;
}
