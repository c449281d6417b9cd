#include "procspace/sampling/sampler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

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

SetSpread set_spread(const Eigen::MatrixXf& distances) {
  const Eigen::Index n = distances.rows();
  if (n < 2) return {};
  std::vector<double> e(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      if (j != i) e[size_t(i)] = std::min(e[size_t(i)], double(distances(j, i)));  // e_i, eq. 4
  double mean = 0.0, var = 0.0;
  for (double v : e) mean += v / double(n);
  for (double v : e) var += (v - mean) * (v - mean) / double(n);
  return {mean, mean > 0.0 ? std::sqrt(var) / mean : 0.0};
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

std::vector<size_t> energy_thinning(const Eigen::MatrixXf& distances,
                                    const std::vector<double>& probabilities, size_t count, double power) {
  const size_t m = static_cast<size_t>(distances.rows());
  if (probabilities.size() != m)
    throw ValidationError(
        fmt::format("energy_thinning: {} probabilities for {} items", probabilities.size(), m));
  if (count > m) throw ValidationError(fmt::format("energy_thinning: cannot keep {} of {} items", count, m));
  std::vector<char> alive(m, 1);
  std::vector<size_t> nearest(m, 0);
  std::vector<float> e(m, std::numeric_limits<float>::infinity());  // e_i of eq. 4 among the items left
  const auto refresh = [&](size_t i) {
    e[i] = std::numeric_limits<float>::infinity();
    for (size_t j = 0; j < m; ++j)
      if (j != i && alive[j] && distances(Eigen::Index(j), Eigen::Index(i)) < e[i])
        e[i] = distances(Eigen::Index(j), Eigen::Index(i)), nearest[i] = j;
  };
  for (size_t i = 0; i < m; ++i) refresh(i);
  std::vector<double> factor(m);
  for (size_t i = 0; i < m; ++i) factor[i] = std::pow(double(m) * probabilities[i], power);
  for (size_t left = m; left > count; --left) {
    size_t worst = m;
    double worst_score = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < m; ++i)
      if (alive[i] && double(e[i]) * factor[i] < worst_score)
        worst = i, worst_score = double(e[i]) * factor[i];
    if (worst == m)
      worst = size_t(std::find(alive.begin(), alive.end(), 1) - alive.begin());  // e all infinite
    alive[worst] = 0;
    for (size_t i = 0; i < m; ++i)
      if (alive[i] && nearest[i] == worst) refresh(i);
  }
  std::vector<size_t> kept;
  for (size_t i = 0; i < m; ++i)
    if (alive[i]) kept.push_back(i);
  return kept;
}

void SamplerOptions::validate() const {
  if (dimension == 0) throw ValidationError("sampler: dimension must be > 0");
  if (target < 4) throw ValidationError(fmt::format("sampler: target {} must be >= 4", target));
  if (initial != 0 && initial < target)
    throw ValidationError(fmt::format("sampler: initial pool {} is smaller than target {}", initial, target));
  if (!(w > 0.0 && w < 1.0)) throw ValidationError(fmt::format("sampler: w = {} must be in (0, 1)", w));
  if (max_iterations < 1) throw ValidationError("sampler: max_iterations must be >= 1");
  if (!std::isfinite(probability_power) || probability_power < 0.0)
    throw ValidationError(fmt::format("sampler: probability_power = {} must be >= 0", probability_power));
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

  const DrawFn draw = options.draw ? options.draw : [&](uint64_t seed) {
    return unit_params_from_seed(seed, options.dimension);
  };
  const auto draw_checked = [&](uint64_t seed) {
    std::vector<double> unit = draw(seed);
    if (unit.size() != options.dimension)
      throw ValidationError(fmt::format("pool draw of seed {} has {} parameters, not {}", seed, unit.size(),
                                        options.dimension));
    return unit;
  };
  SamplerResult result;
  std::vector<FeatureVector> pool_features;
  std::vector<std::vector<double>> pool_params;
  std::vector<size_t> members;  // pool indices of the shapes in this iteration's C-tree
  Eigen::MatrixXf distances;    // among `members`
  std::mt19937_64 rng(options.seed);
  for (size_t iteration = 1; iteration <= options.max_iterations; ++iteration) {
    // (1) new random samples and their features, added to the N kept so far.
    const size_t old_size = result.pool_seeds.size();
    const size_t add = iteration == 1 ? initial : batch;
    std::vector<std::vector<double>> new_params;
    for (size_t k = 0; k < add; ++k) {
      const uint64_t seed = sample_seed(options.seed, old_size + k);
      result.pool_seeds.push_back(seed);
      new_params.push_back(draw_checked(seed));
    }
    pool_params.insert(pool_params.end(), new_params.begin(), new_params.end());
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
    const size_t kept = members.size();
    for (size_t k = 0; k < add; ++k) members.push_back(old_size + k);
    const size_t n = members.size();
    Eigen::MatrixXf grown = Eigen::MatrixXf::Zero(Eigen::Index(n), Eigen::Index(n));
    grown.topLeftCorner(Eigen::Index(kept), Eigen::Index(kept)) = distances;
    for (size_t i = kept; i < n; ++i) {
      for (size_t j = 0; j < i; ++j) {
        const double d = distance(pool_features[members[i]], pool_features[members[j]]);
        if (!std::isfinite(d) || d < 0.0)
          throw ValidationError(
              fmt::format("distance between samples {} and {} is {}", members[i], members[j], d));
        grown(Eigen::Index(i), Eigen::Index(j)) = grown(Eigen::Index(j), Eigen::Index(i)) = float(d);
      }
      if (i % 64 == 0) check_cancel();
    }
    distances = std::move(grown);
    if (iteration == 1)  // the first N drawn: a plain sample of the pool's distribution, of the target size
      result.pool_spread =
          set_spread(distances.topLeftCorner(Eigen::Index(options.target), Eigen::Index(options.target)));

    // (2) the C-tree over them, (3) subsampling back to N.
    // The C-tree over the N + N/2; eq. 1's P_i drive step (3) only under the probability rule or a P_i power,
    // so energy thinning alone builds it once, in the last round (it is what the dataset stores and
    // ctree-plot draws).
    const auto build_tree = [&] {
      CTreeOptions ctree_options = options.ctree;
      ctree_options.quartets.seed = sample_seed(options.ctree.quartets.seed, iteration);
      CTreeBuild build = build_ctree(distances, ctree_options);
      check_cancel();
      for (size_t i = 0; i < n; ++i) build.tree.labels[i] = std::to_string(members[i]);
      return build;
    };
    const bool needs_p = options.rule == SubsampleRule::kProbability || options.probability_power != 0.0;
    std::optional<CTreeBuild> build;
    if (needs_p) build = build_tree();
    const std::vector<double> p =
        needs_p ? selection_probabilities(build->tree) : std::vector<double>(n, 1.0 / double(n));  // eq. 1
    const std::vector<size_t> keep =
        options.rule == SubsampleRule::kProbability
            ? weighted_sample(p, options.target, rng)
            : energy_thinning(distances, p, options.target, options.probability_power);
    std::vector<Eigen::Index> rows(keep.begin(), keep.end());
    const Eigen::MatrixXf kept_distances = distances(rows, rows);
    result.energies.push_back(ctree_energy(kept_distances));  // E_t, eq. 3-4 over the N kept
    result.converged = energy_converged(result.energies, options.w);
    if (!build && (result.converged || iteration == options.max_iterations)) build = build_tree();
    if (build) result.ctree = std::move(build->tree);
    distances = kept_distances;
    std::vector<size_t> next;
    for (size_t i : keep) next.push_back(members[i]);
    members = std::move(next);

    SamplerProgress report;
    report.iteration = iteration;
    report.pool_size = result.pool_seeds.size();
    report.ctree_size = n;
    report.energy = result.energies.back();
    report.elapsed_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.quartets = build ? build->quartet_count : 0;
    report.eta_seconds = result.converged ? 0.0
                                          : report.elapsed_seconds / double(iteration) *
                                                double(options.max_iterations - iteration);
    if (!result.converged && iteration == options.max_iterations)
      report.message =
          fmt::format("warning: eq. 2 did not hold within {} iterations; stopping at the cap", iteration);
    if (progress) progress(report);
    if (result.converged) break;
  }
  result.selected = members;  // already increasing: kept in pool order
  result.selected_spread = set_spread(distances);
  for (size_t i : result.selected) {
    result.params.push_back(pool_params[i]);
    result.features.push_back(pool_features[i]);
  }
  return result;
}

}  // namespace procspace
