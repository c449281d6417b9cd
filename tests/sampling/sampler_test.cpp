// The iterative C-tree sampler (eq. 2-4) on synthetic features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <string>

#include "procspace/models/error.hpp"
#include "procspace/sampling/sampler.hpp"

namespace procspace {
namespace {

TEST(Energy, MeanNearestNeighbourDistance) {
  Eigen::MatrixXf d(3, 3);  // points 0, 1, 3 on a line
  d << 0, 1, 3, 1, 0, 2, 3, 2, 0;
  EXPECT_NEAR(ctree_energy(d), (1.0 + 1.0 + 2.0) / 3.0, 1e-6);  // eq. 3-4
}

TEST(Energy, StoppingRuleOnMagnitudes) {
  EXPECT_FALSE(energy_converged({1.0, 0.5}, 0.5));
  EXPECT_TRUE(energy_converged({1.0, 0.5, 0.4}, 0.5));   // 0.1 < 0.5 * 0.5
  EXPECT_FALSE(energy_converged({1.0, 0.9, 0.5}, 0.5));  // 0.4 >= 0.5 * 0.1
  EXPECT_FALSE(energy_converged({1.0, 0.5, 0.3}, 0.3));  // 0.2 >= 0.3 * 0.5
  EXPECT_TRUE(energy_converged({1.0, 0.5, 0.3}, 0.5));
}

TEST(Seeds, UnitParamsAreReproducibleAndInRange) {
  const std::vector<double> a = unit_params_from_seed(sample_seed(7, 3), 5),
                            b = unit_params_from_seed(sample_seed(7, 3), 5);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, unit_params_from_seed(sample_seed(7, 4), 5));
  for (double v : a) EXPECT_TRUE(v >= 0.0 && v < 1.0);
}

// A strongly non-linear warp: features crowd near the origin for most parameters.
FeatureVector warp(const std::vector<double>& p) {
  return {float(std::pow(p[0], 4.0)), float(std::pow(p[1], 4.0) * 0.5 + 0.5 * std::pow(p[0] * p[1], 2.0))};
}
std::vector<FeatureVector> warp_batch(const std::vector<std::vector<double>>& ps) {
  std::vector<FeatureVector> out;
  for (const auto& p : ps) out.push_back(warp(p));
  return out;
}
double euclid(const FeatureVector& a, const FeatureVector& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s);
}
// Nearest-neighbour distances within a set.
std::vector<double> nn_distances(const std::vector<FeatureVector>& f) {
  std::vector<double> out;
  for (size_t i = 0; i < f.size(); ++i) {
    double best = 1e300;
    for (size_t j = 0; j < f.size(); ++j)
      if (j != i) best = std::min(best, euclid(f[i], f[j]));
    out.push_back(best);
  }
  return out;
}

TEST(Sampler, RunsReportsAndReturnsTheTarget) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 60;
  o.max_iterations = 4;
  o.seed = 3;
  std::vector<SamplerProgress> reports;
  const SamplerResult r =
      run_ctree_sampler(o, warp_batch, euclid, [&](const SamplerProgress& p) { reports.push_back(p); });
  ASSERT_EQ(r.selected.size(), 60u);
  EXPECT_EQ(std::set<size_t>(r.selected.begin(), r.selected.end()).size(), 60u);
  EXPECT_EQ(r.params.size(), 60u);
  ASSERT_EQ(reports.size(), r.iterations());
  EXPECT_EQ(reports[0].pool_size, 120u);  // initial pool 2 N
  EXPECT_EQ(reports[0].ctree_size, 120u);
  if (reports.size() > 1) {
    EXPECT_EQ(reports[1].pool_size, 150u);  // + N / 2 drawn
    EXPECT_EQ(reports[1].ctree_size, 90u);  // the N kept + N / 2 new
    EXPECT_EQ(r.ctree.n_leaves, 90u);
  }
  // The last C-tree's leaves are labelled by pool index and hold every selected sample.
  std::set<std::string> labels(r.ctree.labels.begin(), r.ctree.labels.end());
  for (size_t i : r.selected) EXPECT_TRUE(labels.count(std::to_string(i))) << i;
  for (double e : r.energies) EXPECT_GT(e, 0.0);
  for (size_t i = 0; i < r.pool_seeds.size(); ++i)  // ctree-plot regenerates any leaf from its pool index
    EXPECT_EQ(r.pool_seeds[i], sample_seed(o.seed, i));
  for (size_t k = 0; k < 60; ++k) {
    EXPECT_EQ(r.params[k], unit_params_from_seed(r.pool_seeds[r.selected[k]], 2));
    EXPECT_EQ(r.features[k], warp(r.params[k]));
  }
  EXPECT_EQ(r.converged, energy_converged(r.energies, o.w));
  if (!r.converged) {
    EXPECT_NE(reports.back().message.find("warning"), std::string::npos);
  }
}

TEST(Sampler, IterationCapWarns) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 20;
  o.max_iterations = 2;  // eq. 2 needs three energies: cannot hold
  std::string message;
  const SamplerResult r =
      run_ctree_sampler(o, warp_batch, euclid, [&](const SamplerProgress& p) { message = p.message; });
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations(), 2u);
  EXPECT_NE(message.find("warning"), std::string::npos);
}

TEST(Sampler, CancellationThrows) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 20;
  std::atomic<bool> cancel{false};
  const auto features = [&](const std::vector<std::vector<double>>& ps) {
    cancel = true;
    return warp_batch(ps);
  };
  EXPECT_THROW(run_ctree_sampler(o, features, euclid, {}, &cancel), CancelledError);
}

TEST(Sampler, BadOptionsAndFeaturesAreRejected) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 20;
  o.w = 1.5;
  EXPECT_THROW(run_ctree_sampler(o, warp_batch, euclid), ValidationError);
  o.w = 0.5;
  const auto ragged = [](const std::vector<std::vector<double>>& ps) {
    std::vector<FeatureVector> out = warp_batch(ps);
    out.back().push_back(1.0f);
    return out;
  };
  EXPECT_THROW(run_ctree_sampler(o, ragged, euclid), ValidationError);
}

TEST(EnergyThinning, DropsTheMostRedundantShapeFirst) {
  Eigen::MatrixXf d(5, 5);  // points 0, 0.01, 1, 2, 3 on a line
  const float x[5] = {0.0f, 0.01f, 1.0f, 2.0f, 3.0f};
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) d(i, j) = std::abs(x[i] - x[j]);
  const std::vector<double> flat(5, 0.2);
  const std::vector<size_t> kept = energy_thinning(d, flat, 4, 1.0);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_TRUE(kept == (std::vector<size_t>{1, 2, 3, 4}) || kept == (std::vector<size_t>{0, 2, 3, 4}));
  // P_i breaks the tie of the close pair: the less probable one goes.
  EXPECT_EQ(energy_thinning(d, {0.1, 0.3, 0.2, 0.2, 0.2}, 4, 1.0), (std::vector<size_t>{1, 2, 3, 4}));
  EXPECT_EQ(energy_thinning(d, {0.3, 0.1, 0.2, 0.2, 0.2}, 4, 1.0), (std::vector<size_t>{0, 2, 3, 4}));
  EXPECT_THROW(energy_thinning(d, flat, 6), ValidationError);
  EXPECT_THROW(energy_thinning(d, {0.5, 0.5}, 2), ValidationError);
}

struct Spread {
  double energy = 0.0;  // mean nearest-neighbour distance, E of eq. 3 over the set
  double cv = 0.0;      // coefficient of variation of the nearest-neighbour distances
};
Spread spread(const std::vector<FeatureVector>& f) {
  const std::vector<double> nn = nn_distances(f);
  const double mean = std::accumulate(nn.begin(), nn.end(), 0.0) / double(nn.size());
  double var = 0.0;
  for (double v : nn) var += (v - mean) * (v - mean);
  return {mean, std::sqrt(var / double(nn.size())) / mean};
}

// The warp crowds features near the origin: uniform parameters give a clumped shape set (nearest-neighbour
// CV 1.12). Measured, N = 150, 6 iterations: E 0.0503 vs 0.0265, CV 0.32 vs 1.12 (probability_power 1:
// E 0.046, CV 0.57; eq. 1 draws alone: E 0.021-0.025, CV 1.4-1.7, no better than uniform).
TEST(Sampler, SubsampleIsMoreEvenThanUniformParameterSampling) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 150;
  o.max_iterations = 6;
  o.w = 0.2;  // a strict eq. 2: stop only when E has levelled off
  o.seed = 11;
  o.rule = SubsampleRule::kEnergyThinning;
  const SamplerResult r = run_ctree_sampler(o, warp_batch, euclid);
  std::vector<std::vector<double>> uniform;
  for (size_t k = 0; k < 150; ++k) uniform.push_back(unit_params_from_seed(sample_seed(99, k), 2));
  const Spread ctree = spread(r.features), flat = spread(warp_batch(uniform));
  RecordProperty("E_ctree", std::to_string(ctree.energy));
  RecordProperty("E_uniform", std::to_string(flat.energy));
  std::printf("E ctree %.5f (nn cv %.3f), uniform %.5f (nn cv %.3f), %zu iterations, pool %zu\n",
              ctree.energy, ctree.cv, flat.energy, flat.cv, r.iterations(), r.pool_seeds.size());
  EXPECT_GT(ctree.energy, 1.6 * flat.energy);
  EXPECT_LT(ctree.cv, 0.5 * flat.cv);
  EXPECT_NEAR(r.energies.back(), ctree.energy, 1e-5);  // E_t is over the N kept
  EXPECT_NEAR(r.selected_spread.energy, ctree.energy, 1e-5);
  EXPECT_NEAR(r.selected_spread.nn_cv, ctree.cv, 1e-4);
  // The sampler's own baseline, its first N draws, is as clumped as the independent uniform sample.
  EXPECT_GT(r.pool_spread.nn_cv, 0.8);
  EXPECT_LT(r.pool_spread.energy, 0.035);
  EXPECT_GT(r.energies.back(), r.energies.front());  // and rises as the set spreads out
}

// Why step (3) thins by e_i: the same loop with eq. 1 draws alone is no more even than uniform parameters.
TEST(Sampler, Eq1DrawsAloneSpreadLessThanEnergyThinning) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 150;
  o.max_iterations = 6;
  o.w = 0.2;
  o.seed = 11;
  o.rule = SubsampleRule::kEnergyThinning;
  const Spread thinned = spread(run_ctree_sampler(o, warp_batch, euclid).features);
  o.rule = SubsampleRule::kProbability;
  const Spread drawn = spread(run_ctree_sampler(o, warp_batch, euclid).features);
  std::printf("eq. 1 draws: E %.5f (nn cv %.3f); energy thinning: E %.5f (nn cv %.3f)\n", drawn.energy,
              drawn.cv, thinned.energy, thinned.cv);
  EXPECT_LT(thinned.cv, 0.5 * drawn.cv);
  EXPECT_GT(thinned.energy, 1.5 * drawn.energy);
}

}  // namespace
}  // namespace procspace
