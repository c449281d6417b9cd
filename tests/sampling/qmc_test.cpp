// Quartets MaxCut recovers known trees from their quartets: with every induced quartet of a binary tree it
// returns that tree (Snir & Rao 2010), and it degrades gracefully on sampled or flipped quartets.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "common/random_trees.hpp"
#include "common/robinson_foulds.hpp"
#include "procspace/models/error.hpp"
#include "procspace/sampling/qmc.hpp"

namespace procspace {
namespace {

size_t rf_to_truth(const test::RandomTree& truth, const std::vector<Quartet>& quartets) {
  const UnrootedTree tree = quartets_maxcut(truth.n_leaves, quartets);
  tree.validate();
  return test::robinson_foulds(tree.adjacency, truth.adjacency, truth.n_leaves);
}

// n <= 30: all C(n,4) induced quartets.
TEST(Qmc, AllInducedQuartetsGiveTheExactTree) {
  for (size_t n : {4, 5, 8, 13, 21, 30})
    for (uint64_t seed : {1, 2, 3}) {
      const test::RandomTree truth = test::random_binary_tree(n, seed);
      const std::vector<Quartet> quartets = all_quartets(test::tree_metric_matrix(truth));
      EXPECT_EQ(rf_to_truth(truth, quartets), 0u) << "n = " << n << ", seed = " << seed;
    }
}

// n > 30: the multi-scale sample of sample_quartets (12 log2 n per taxon: 1860 quartets at n = 31, 18400
// at n = 200, 54000 at n = 500). Session 1's cut search (spectral start + single flips) missed small clades
// at n >= 100; with the sweep, rank-2 and exhaustive candidates and the violation penalty it is exact here.
TEST(Qmc, SampledInducedQuartetsGiveTheExactTree) {
  for (size_t n : {31, 48, 64, 100, 200})
    for (uint64_t seed : {4, 5, 6, 7, 8, 9}) {
      const test::RandomTree truth = test::random_binary_tree(n, seed);
      const std::vector<Quartet> quartets = sample_quartets(test::tree_metric_matrix(truth), {.seed = seed});
      EXPECT_EQ(rf_to_truth(truth, quartets), 0u) << "n = " << n << ", seed = " << seed;
    }
}

// n = 500: measured normalized RF 0, 0.002, 0.002, 0, 0.042, 0 on seeds 4..9 (RF 0 or 1 wrong split on five).
TEST(Qmc, SampledInducedQuartetsGiveANearTreeAt500) {
  size_t exact = 0;
  for (uint64_t seed : {4, 5, 6, 7, 8, 9}) {
    const test::RandomTree truth = test::random_binary_tree(500, seed);
    const std::vector<Quartet> quartets = sample_quartets(test::tree_metric_matrix(truth), {.seed = seed});
    const size_t rf = rf_to_truth(truth, quartets);
    exact += rf == 0;
    EXPECT_LE(double(rf) / (2.0 * 497.0), 0.05) << "seed = " << seed;
  }
  EXPECT_GE(exact, 3u);
}

// Multiplicative noise d (1 + sigma N(0,1)) on the tree metric, n = 200: measured normalized RF <= 0.006 at
// sigma = 1%, <= 0.051 at 5%, <= 0.183 at 10% (seeds 4..9). Bounds with some slack.
TEST(Qmc, NoisyDistancesDegradeGracefully) {
  for (const auto& [sigma, bound] : {std::pair{0.01, 0.02}, std::pair{0.05, 0.08}, std::pair{0.10, 0.25}})
    for (uint64_t seed : {4, 5, 6}) {
      const test::RandomTree truth = test::random_binary_tree(200, seed);
      Eigen::MatrixXf d = test::tree_metric_matrix(truth);
      std::mt19937_64 rng(seed);
      std::normal_distribution<double> normal;
      for (Eigen::Index i = 0; i < d.rows(); ++i)
        for (Eigen::Index j = i + 1; j < d.cols(); ++j)
          d(i, j) = d(j, i) = float(double(d(i, j)) * std::max(0.0, 1.0 + sigma * normal(rng)));
      const std::vector<Quartet> quartets = sample_quartets(d, {.seed = seed});
      EXPECT_LE(double(rf_to_truth(truth, quartets)) / (2.0 * 197.0), bound)
          << "sigma = " << sigma << ", seed = " << seed;
    }
}

// Every cut is tried below exhaustive_below taxa: all quartets of a 12-leaf tree, exact.
TEST(Qmc, ExhaustiveCutsRecoverSmallTrees) {
  for (uint64_t seed : {1, 2, 3}) {
    const test::RandomTree truth = test::random_binary_tree(12, seed);
    const UnrootedTree tree = quartets_maxcut(12, all_quartets(test::tree_metric_matrix(truth)),
                                              {.random_starts = 0, .exhaustive_below = 12});
    EXPECT_EQ(test::robinson_foulds(tree.adjacency, truth.adjacency, 12), 0u) << "seed " << seed;
  }
}

TEST(Qmc, RandomThirtyPercentSubsetGivesSmallError) {
  for (uint64_t seed : {6, 7, 8}) {
    const test::RandomTree truth = test::random_binary_tree(30, seed);
    std::vector<Quartet> quartets = all_quartets(test::tree_metric_matrix(truth));
    std::mt19937_64 rng(seed);
    std::shuffle(quartets.begin(), quartets.end(), rng);
    quartets.resize(quartets.size() * 3 / 10);
    const UnrootedTree tree = quartets_maxcut(30, quartets);
    EXPECT_LE(test::normalized_robinson_foulds(tree.adjacency, truth.adjacency, 30), 0.1) << "seed " << seed;
  }
}

TEST(Qmc, TenPercentFlippedQuartetsGiveSmallError) {
  for (uint64_t seed : {9, 10, 11}) {
    const test::RandomTree truth = test::random_binary_tree(30, seed);
    std::vector<Quartet> quartets = all_quartets(test::tree_metric_matrix(truth));
    std::mt19937_64 rng(seed);
    for (Quartet& q : quartets)
      if (rng() % 10 == 0) std::swap(q.b, q.c);  // ab|cd -> ac|bd, a wrong topology
    const UnrootedTree tree = quartets_maxcut(30, quartets);
    EXPECT_LE(test::normalized_robinson_foulds(tree.adjacency, truth.adjacency, 30), 0.1) << "seed " << seed;
  }
}

// Contradictory input (random topologies and weights) still gives a valid binary tree at every cut size,
// including the exhaustive range and spectral/rank-2 starts on nearly structureless graphs.
TEST(Qmc, RandomQuartetsGiveAValidBinaryTree) {
  for (size_t n : {5, 13, 40, 150}) {
    std::mt19937_64 rng(n);
    std::vector<Quartet> quartets;
    for (size_t k = 0; k < 20 * n; ++k) {
      std::vector<int> t(n);
      std::iota(t.begin(), t.end(), 0);
      std::shuffle(t.begin(), t.end(), rng);
      quartets.push_back({t[0], t[1], t[2], t[3], double(rng() % 100) / 10.0});
    }
    const UnrootedTree tree = quartets_maxcut(n, quartets);
    EXPECT_NO_THROW(tree.validate()) << "n = " << n;
    EXPECT_EQ(tree.adjacency.size(), 2 * n - 2) << "n = " << n;
  }
}

TEST(Qmc, TaxaWithoutQuartetsStillGiveABinaryTree) {
  const UnrootedTree tree = quartets_maxcut(9, {{0, 1, 2, 3, 1.0}});
  EXPECT_NO_THROW(tree.validate());
  EXPECT_EQ(tree.adjacency.size(), 16u);
  EXPECT_NO_THROW(quartets_maxcut(3, {}).validate());
  EXPECT_NO_THROW(quartets_maxcut(2, {}).validate());
}

// The starts of a cut run on several threads with their random draws taken in the one-thread order: the
// same tree, node for node (adjacency lists equal, not only RF 0), on noisy quartets where starts disagree.
TEST(Qmc, ThreadsGiveTheSameTree) {
  for (uint64_t seed : {4, 5}) {
    const test::RandomTree truth = test::random_binary_tree(300, seed);
    Eigen::MatrixXf d = test::tree_metric_matrix(truth);
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.1f);
    for (Eigen::Index i = 0; i < d.rows(); ++i)
      for (Eigen::Index j = i + 1; j < d.cols(); ++j) d(i, j) = d(j, i) = d(i, j) * (1.0f + noise(rng));
    const std::vector<Quartet> quartets = sample_quartets(d, {.seed = seed});
    QmcOptions one, two;
    two.threads = 2;
    EXPECT_EQ(quartets_maxcut(300, quartets, one).adjacency, quartets_maxcut(300, quartets, two).adjacency)
        << "seed = " << seed;
  }
}

TEST(Qmc, RejectsBadQuartets) {
  EXPECT_THROW(quartets_maxcut(4, {{0, 1, 2, 4, 1.0}}), ValidationError);
  EXPECT_THROW(quartets_maxcut(4, {{0, 1, 2, 2, 1.0}}), ValidationError);
  EXPECT_THROW(quartets_maxcut(4, {{0, 1, 2, 3, -1.0}}), ValidationError);
}

TEST(Qmc, ValidateCatchesBrokenTrees) {
  UnrootedTree t{4, {{4}, {4}, {5}, {5}, {0, 1, 5}, {2, 3, 4}}};
  EXPECT_NO_THROW(t.validate());
  t.adjacency[5].pop_back();
  EXPECT_THROW(t.validate(), ValidationError);
}

}  // namespace
}  // namespace procspace
