#include "common/robinson_foulds.hpp"

#include <cstdint>
#include <set>
#include <stdexcept>

namespace procspace::test {
namespace {

using Split = std::vector<uint64_t>;  // bitset of the leaves on the side without leaf 0

std::set<Split> splits(const Adjacency& adj, size_t n) {
  if (n < 4) return {};
  if (adj.size() < n || adj[0].size() != 1) throw std::invalid_argument("leaf 0 must have degree 1");
  const size_t words = (n + 63) / 64;
  std::vector<Split> below(adj.size(), Split(words, 0));
  std::vector<int> parent(adj.size(), -2), order;
  std::vector<int> stack{0};
  parent[0] = -1;
  while (!stack.empty()) {  // preorder from leaf 0
    const int v = stack.back();
    stack.pop_back();
    order.push_back(v);
    for (int u : adj[size_t(v)])
      if (parent[size_t(u)] == -2) parent[size_t(u)] = v, stack.push_back(u);
  }
  if (order.size() != adj.size()) throw std::invalid_argument("tree is not connected");
  std::set<Split> out;
  for (size_t k = order.size(); k-- > 1;) {
    const int v = order[k];
    if (size_t(v) < n) below[size_t(v)][size_t(v) / 64] |= uint64_t(1) << (size_t(v) % 64);
    size_t count = 0;
    for (uint64_t w : below[size_t(v)]) count += size_t(__builtin_popcountll(w));
    if (count >= 2 && count <= n - 2) out.insert(below[size_t(v)]);
    const int p = parent[size_t(v)];
    for (size_t w = 0; w < words; ++w) below[size_t(p)][w] |= below[size_t(v)][w];
  }
  return out;
}

}  // namespace

size_t robinson_foulds(const Adjacency& a, const Adjacency& b, size_t n_leaves) {
  const std::set<Split> sa = splits(a, n_leaves), sb = splits(b, n_leaves);
  size_t missing = 0;
  for (const Split& s : sa) missing += sb.count(s) == 0;
  for (const Split& s : sb) missing += sa.count(s) == 0;
  return missing;
}

double normalized_robinson_foulds(const Adjacency& a, const Adjacency& b, size_t n_leaves) {
  if (n_leaves <= 3) return 0.0;
  return double(robinson_foulds(a, b, n_leaves)) / (2.0 * double(n_leaves - 3));
}

}  // namespace procspace::test
