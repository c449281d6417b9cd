#include "procspace/sampling/sampler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace procspace {

double ctree_energy(const Eigen::MatrixXf& distances) {
  const Eigen::Index n = distances.rows();
  if (n < 2) return 0.0;
  double total = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    float nearest = std::numeric_limits<float>::infinity();
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) nearest = std::min(nearest, distances(j, i));
    total += nearest;  // e_i, eq. 4
  }
  return total / double(n);  // eq. 3
}

bool energy_converged(const std::vector<double>& energies, double w) {
  const size_t t = energies.size();
  if (t < 3) return false;
  // Eq. 2 on magnitudes (E is decreasing): |E_t - E_{t-1}| < w |E_{t-1} - E_{t-2}|.
  return std::abs(energies[t - 1] - energies[t - 2]) < w * std::abs(energies[t - 2] - energies[t - 3]);
}

std::vector<double> unit_params_from_seed(uint64_t seed, size_t dimension) {
  std::mt19937_64 rng(seed);
  std::vector<double> unit(dimension);
  for (double& u : unit) u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
  return unit;
}

uint64_t sample_seed(uint64_t master_seed, uint64_t index) {
  uint64_t z = master_seed + 0x9e3779b97f4a7c15ULL * (index + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

void SamplerOptions::validate() const {
  if (dimension == 0) throw ValidationError("sampler: dimension must be > 0");
  if (target < 4) throw ValidationError(fmt::format("sampler: target {} must be >= 4", target));
  if (initial != 0 && initial < target)
    throw ValidationError(fmt::format("sampler: initial pool {} is smaller than target {}", initial, target));
  if (!(w > 0.0 && w < 1.0)) throw ValidationError(fmt::format("sampler: w = {} must be in (0, 1)", w));
  if (max_iterations < 1) throw ValidationError("sampler: max_iterations must be >= 1");
}

SamplerResult run_ctree_sampler(const SamplerOptions& options, const FeatureFn& features,
                                const FeatureDistanceFn& distance, const ProgressFn& progress,
                                const std::atomic<bool>* cancel) {
  options.validate();
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const auto check_cancel = [&] {
    if (cancel && cancel->load()) throw CancelledError("sampling cancelled");
  };
  const size_t initial = options.initial ? options.initial : 2 * options.target;
  const size_t batch = options.batch ? options.batch : std::max<size_t>(1, options.target / 2);

  SamplerResult result;
  std::vector<FeatureVector> pool_features;
  Eigen::MatrixXf distances;
  std::mt19937_64 rng(options.seed);
  for (size_t iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // (1) new random samples, their features, and the new rows of the distance matrix.
    const size_t old_size = result.pool_seeds.size();
    const size_t add = iteration == 1 ? initial : batch;
    std::vector<std::vector<double>> new_params;
    for (size_t k = 0; k < add; ++k) {
      const uint64_t seed = sample_seed(options.seed, old_size + k);
      result.pool_seeds.push_back(seed);
      new_params.push_back(unit_params_from_seed(seed, options.dimension));
    }
    std::vector<FeatureVector> new_features = features(new_params);
    if (new_features.size() != add)
      throw ValidationError(
          fmt::format("feature function returned {} vectors for {} samples", new_features.size(), add));
    for (const FeatureVector& f : new_features) {
      if (f.size() != new_features.front().size() ||
          (!pool_features.empty() && f.size() != pool_features[0].size()))
        throw ValidationError(
            fmt::format("feature vectors of different sizes ({} and {})", f.size(),
                        pool_features.empty() ? new_features[0].size() : pool_features[0].size()));
      pool_features.push_back(f);
    }
    check_cancel();
    const size_t n = pool_features.size();
    Eigen::MatrixXf grown = Eigen::MatrixXf::Zero(Eigen::Index(n), Eigen::Index(n));
    grown.topLeftCorner(Eigen::Index(old_size), Eigen::Index(old_size)) = distances;
    for (size_t i = old_size; i < n; ++i) {
      for (size_t j = 0; j < i; ++j) {
        const double d = distance(pool_features[i], pool_features[j]);
        if (!std::isfinite(d) || d < 0.0)
          throw ValidationError(fmt::format("distance between samples {} and {} is {}", i, j, d));
        grown(Eigen::Index(i), Eigen::Index(j)) = grown(Eigen::Index(j), Eigen::Index(i)) = float(d);
      }
      if (i % 64 == 0) check_cancel();
    }
    distances = std::move(grown);
    result.energies.push_back(ctree_energy(distances));  // E_t, eq. 3-4

    // (2) the C-tree over the pool, (3) subsampling by P_i (eq. 1).
    CTreeOptions ctree_options = options.ctree;
    ctree_options.quartets.seed = sample_seed(options.ctree.quartets.seed, iteration);
    CTreeBuild build = build_ctree(distances, ctree_options);
    check_cancel();
    result.selected = weighted_sample(selection_probabilities(build.tree), options.target, rng);
    result.ctree = std::move(build.tree);
    result.converged = energy_converged(result.energies, options.w);

    SamplerProgress report;
    report.iteration = iteration;
    report.pool_size = n;
    report.energy = result.energies.back();
    report.elapsed_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.quartets = build.quartet_count;
    report.eta_seconds = result.converged ? 0.0
                                          : report.elapsed_seconds / double(iteration) *
                                                double(options.max_iterations - iteration);
    if (!result.converged && iteration == options.max_iterations)
      report.message =
          fmt::format("warning: eq. 2 did not hold within {} iterations; stopping at the cap", iteration);
    if (progress) progress(report);
    if (result.converged) break;
  }
  for (size_t i : result.selected) {
    result.params.push_back(unit_params_from_seed(result.pool_seeds[i], options.dimension));
    result.features.push_back(pool_features[i]);
  }
  return result;
}

}  // namespace procspace
