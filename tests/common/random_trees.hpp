// Random unrooted binary trees with edge lengths and their tree metrics, for tests that must recover them.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "common/robinson_foulds.hpp"

namespace procspace::test {

struct RandomTree {
  size_t n_leaves = 0;
  Adjacency adjacency;                       // leaves 0..n-1, internal n..2n-3
  std::vector<std::vector<double>> lengths;  // lengths[v][k]: length of edge v - adjacency[v][k]
};

// Uniform-ish random binary topology (each leaf attached to a random existing edge), edge lengths uniform in
// [min_length, max_length]. n >= 3.
RandomTree random_binary_tree(size_t n_leaves, uint64_t seed, double min_length = 0.1,
                              double max_length = 1.0);
// n x n path-length distances between leaves (row-major).
std::vector<double> tree_metric(const RandomTree& tree);
Eigen::MatrixXf tree_metric_matrix(const RandomTree& tree);  // the same as an n x n float matrix

}  // namespace procspace::test
