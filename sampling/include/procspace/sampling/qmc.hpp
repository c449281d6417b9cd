// Quartets MaxCut (Snir & Rao 2010): an unrooted binary tree on n taxa from weighted quartets, by recursive
// max cuts of the good/bad quartet graphs (notes/algorithms.md).
#pragma once
#include <cstdint>
#include <vector>

#include "procspace/sampling/quartets.hpp"

namespace procspace {

// Nodes 0..n_leaves-1 are the taxa (leaves), nodes n_leaves.. are internal; undirected adjacency lists.
struct UnrootedTree {
  size_t n_leaves = 0;
  std::vector<std::vector<int>> adjacency;
  // Throws ValidationError unless it is a tree (connected, acyclic), leaves have degree 1 (n >= 2) and, when
  // `binary`, every internal node has degree 3.
  void validate(bool binary = true) const;
};

struct QmcOptions {
  int power_iterations =
      60;  // spectral start: power iterations for the lowest eigenvector of Good - alpha*Bad
  int exact_eigen_below = 96;  // below this many taxa use a dense eigensolver instead
  int alpha_steps = 6;         // Dinkelbach steps alpha <- good/bad of the last cut
  int random_starts = 8;       // random +-1 starts per alpha step beside the spectral one
  uint64_t seed = 1;
};

// Binary unrooted tree on n_taxa leaves. Taxa spanned by no quartet are joined arbitrarily (still binary).
// Throws ValidationError for a quartet that fails Quartet::validate(n_taxa).
UnrootedTree quartets_maxcut(size_t n_taxa, const std::vector<Quartet>& quartets,
                             const QmcOptions& options = {});

}  // namespace procspace
