// Quartets MaxCut (Snir & Rao, IEEE/ACM TCBB 2010; Yumer et al. 2015 [41] build the C-tree with it): an
// unrooted binary tree on n taxa from weighted quartets, by recursive max cuts of the good/bad quartet
// graphs.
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

// The cut of each node: Dinkelbach steps on alpha, each taking the best good/bad ratio over candidates (the
// spectral vector's sign and its threshold sweep, Burer-Monteiro-Zhang rank-2 half-plane cuts, random
// starts), each a local max cut of Good - alpha*Bad polished by flips on the ratio; every cut when small.
struct QmcOptions {
  int power_iterations = 60;   // power iterations for the spectral vector at >= exact_eigen_below taxa
  int exact_eigen_below = 96;  // below this many taxa use a dense eigensolver instead
  int alpha_steps = 6;         // Dinkelbach steps alpha <- good/bad of the best cut so far
  int random_starts = 8;       // random +-1 starts per alpha step
  int rank2_starts = 2;        // Burer-Monteiro-Zhang rank-2 starts per alpha step
  int rank2_sweeps = 12;       // coordinate sweeps of each rank-2 start
  // Cuts are compared on good / (bad + penalty * violated), violated: quartets with both bad edges cut.
  // A true split of a tree violates none of its quartets; the plain ratio can prefer a balanced non-split
  // when quartets are sampled unevenly (measured: n = 500 random trees).
  double violation_penalty = 8.0;
  int exhaustive_below = 12;  // up to this many taxa (at most 24) every cut is tried, 2^(s-1) of them
  uint64_t seed = 1;
  // Threads for the starts of each alpha step (the same tree for any number: their draws are taken in
  // order, and they are compared in order).
  int threads = 1;
};

// Binary unrooted tree on n_taxa leaves. Taxa spanned by no quartet are joined arbitrarily (still binary).
// Throws ValidationError for a quartet that fails Quartet::validate(n_taxa).
UnrootedTree quartets_maxcut(size_t n_taxa, const std::vector<Quartet>& quartets,
                             const QmcOptions& options = {});

}  // namespace procspace
