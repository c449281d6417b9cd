// The iterative C-tree sampler (eq. 2-4) on synthetic features.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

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
  EXPECT_EQ(r.ctree.n_leaves, r.pool_seeds.size());
  ASSERT_EQ(reports.size(), r.iterations());
  EXPECT_EQ(reports[0].pool_size, 120u);  // initial pool 2 N
  if (reports.size() > 1) {
    EXPECT_EQ(reports[1].pool_size, 150u);  // + N / 2
  }
  for (double e : r.energies) EXPECT_GT(e, 0.0);  // E over the pool is not monotone: new shapes count too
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

// On the warp the C-tree subsample has a larger mean nearest-neighbour distance (E of eq. 3 over the set)
// than uniform parameter sampling: measured 0.0275 vs 0.0265. Its nearest-neighbour spread is NOT smaller
// (coefficient of variation 1.45 vs 1.12): eq. 1 draws are still random, so this is only printed.
TEST(Sampler, SubsampleHasLargerEnergyThanUniformParameterSampling) {
  SamplerOptions o;
  o.dimension = 2;
  o.target = 150;
  o.max_iterations = 5;
  o.seed = 11;
  const SamplerResult r = run_ctree_sampler(o, warp_batch, euclid);
  std::vector<std::vector<double>> uniform;
  for (size_t k = 0; k < 150; ++k) uniform.push_back(unit_params_from_seed(sample_seed(99, k), 2));
  const auto stats = [](const std::vector<double>& nn) {
    const double mean = std::accumulate(nn.begin(), nn.end(), 0.0) / double(nn.size());
    double var = 0.0;
    for (double v : nn) var += (v - mean) * (v - mean);
    return std::pair{mean, std::sqrt(var / double(nn.size())) / mean};
  };
  const auto [e_ctree, cv_ctree] = stats(nn_distances(r.features));
  const auto [e_uniform, cv_uniform] = stats(nn_distances(warp_batch(uniform)));
  RecordProperty("E_ctree", std::to_string(e_ctree));
  RecordProperty("E_uniform", std::to_string(e_uniform));
  std::printf("E ctree %.5f (nn cv %.3f), uniform %.5f (nn cv %.3f), pool %zu\n", e_ctree, cv_ctree,
              e_uniform, cv_uniform, r.pool_seeds.size());
  EXPECT_GT(e_ctree, e_uniform);
}

}  // namespace
}  // namespace procspace
