// The categorization tree (C-tree, Yumer et al. 2015 "Sampling the Training Data"): the QMC tree rooted at
// its center, selection probabilities P_i (eq. 1), subsampling, Newick output and parsing.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "procspace/sampling/qmc.hpp"
#include "procspace/sampling/quartets.hpp"

namespace procspace {

// Rooted tree: nodes 0..n_leaves-1 are the leaves (leaf i is shape i), the rest internal; root is internal.
struct CTree {
  size_t n_leaves = 0;
  int root = -1;
  std::vector<int> parent;  // -1 for the root
  std::vector<std::vector<int>> children;
  std::vector<std::string> labels;  // one per leaf
  size_t node_count() const { return parent.size(); }
  bool is_leaf(int node) const { return node < static_cast<int>(n_leaves); }
  // Throws ValidationError: parent/children disagree, not a tree, a leaf with children, an internal node with
  // fewer than two children (unless n_leaves == 1), labels missing, empty or repeated.
  void validate() const;
};

// Roots the tree at its center: the node minimizing the maximum path length (edges) to any leaf; of two
// centers (odd diameter) the one nearer leaf 0's farthest leaf. n <= 2 gets an added internal root.
// Labels default to "0".."n-1".
CTree root_at_center(const UnrootedTree& tree, std::vector<std::string> labels = {});
UnrootedTree to_unrooted(const CTree& tree);  // drops the root direction and a degree-2 root

std::vector<int> leaf_depths(const CTree& tree);  // d_i of eq. 1: edges from the root to leaf i
std::vector<int> two_ring_counts(
    const CTree& tree);  // s_i of eq. 1: leaves within 2 edges of leaf i's parent, i included
// P_i = (d_i s_i)^-1 / sum_j (d_j s_j)^-1 (eq. 1), one per leaf, sums to 1.
std::vector<double> selection_probabilities(const CTree& tree);

// `count` distinct indices drawn without replacement with probability proportional to weights
// (Efraimidis-Spirakis keys u^(1/w)), in increasing order. Throws ValidationError if count > #positive
// weights.
std::vector<size_t> weighted_sample(const std::vector<double>& weights, size_t count, std::mt19937_64& rng);

// Newick with the root's children as the outer group, e.g. "((0,1),2,(3,4));". Labels that hold Newick
// punctuation or blanks are single-quoted. No branch lengths.
std::string to_newick(const CTree& tree);
// Reads Newick (quoted labels, branch lengths and internal labels accepted and ignored). Leaves are numbered
// in order of appearance. Throws FormatError naming the character position.
CTree parse_newick(const std::string& text);

// The whole C-tree step: quartets sampled from the distance matrix, QMC, rooted at the center.
struct CTreeOptions {
  QuartetSampling quartets;
  QmcOptions qmc;
};
struct CTreeBuild {
  CTree tree;
  size_t quartet_count = 0;
  double quartet_seconds = 0.0;
  double qmc_seconds = 0.0;
};
CTreeBuild build_ctree(const Eigen::MatrixXf& distances, const CTreeOptions& options = {});

}  // namespace procspace
