// Robinson-Foulds distance between unrooted trees given as adjacency lists (test oracle, independent of
// sampling/).
#pragma once
#include <cstddef>
#include <vector>

namespace procspace::test {

// Nodes 0..n_leaves-1 are the leaves in both trees (same taxa), the rest internal. Degree-2 nodes are
// allowed.
using Adjacency = std::vector<std::vector<int>>;

// Number of non-trivial splits (both sides >= 2 leaves) in one tree and not the other, summed both ways.
size_t robinson_foulds(const Adjacency& a, const Adjacency& b, size_t n_leaves);
// robinson_foulds / (2 (n - 3)), in [0, 1] for binary trees; 0 when n <= 3.
double normalized_robinson_foulds(const Adjacency& a, const Adjacency& b, size_t n_leaves);

}  // namespace procspace::test
