#include "procspace/sampling/pool.hpp"

#include <fmt/format.h>

#include <memory>

#include "procspace/sampling/kde/density.hpp"

namespace procspace {

void PoolSource::validate(size_t dimension) const {
  if (!(kde_fraction >= 0.0 && kde_fraction <= 1.0))
    throw ValidationError(fmt::format("pool: kde_fraction = {} is not in [0, 1]", kde_fraction));
  if (kde_fraction > 0.0 && landmarks.rows() == 0)
    throw ValidationError("pool: kde_fraction > 0 needs landmarks");
  if (landmarks.rows() > 0 && size_t(landmarks.cols()) != dimension)
    throw ValidationError(
        fmt::format("pool: landmarks have {} parameters, the model {}", landmarks.cols(), dimension));
}

DrawFn make_pool_draw(const ProceduralModel& model, const PoolSource& source) {
  source.validate(model.spec().size());
  std::shared_ptr<const kde::KernelDensity> density;
  if (source.kde_fraction > 0.0) density = std::make_shared<const kde::KernelDensity>(source.landmarks);
  return [&model, prior = source.prior, fraction = source.kde_fraction, density](uint64_t seed) {
    if (density) {
      kde::Rng rng(seed ^ 0x6b64652d706f6f6cULL);  // "kde-pool": a stream apart from model.random(seed)
      if (double(rng() >> 11) * 0x1.0p-53 < fraction) {
        const Eigen::VectorXd x = density->sample(rng);
        return std::vector<double>(x.data(), x.data() + x.size());
      }
    }
    // Uniform: the unit vector itself, bit for bit the sampler's draws before the design prior.
    if (prior == Prior::kUniform) return unit_params_from_seed(seed, model.spec().size());
    return model.spec().normalize(model.random(seed, prior));
  };
}

PoolFeatures pool_features(const ProceduralModel& model, const SampleOptions& options, size_t first,
                           size_t count) {
  const DrawFn draw = make_pool_draw(model, options.pool);
  PoolFeatures out;
  std::vector<Params> raw;
  for (size_t k = first; k < first + count; ++k) {
    out.params.push_back(draw(sample_seed(options.sampler.seed, k)));
    raw.push_back(model.spec().denormalize(out.params.back()));
  }
  out.features = extract_features(model, raw, options.features, options.threads);
  return out;
}

SampleResult sample_dataset(const ProceduralModel& model, const SampleOptions& options,
                            const ProgressFn& progress, const BatchProgressFn& batch_progress,
                            const std::atomic<bool>* cancel) {
  const std::unique_ptr<FeatureExtractor> extractor = make_feature_extractor(model.name(), options.features);
  SamplerOptions sampler = options.sampler;
  sampler.dimension = model.spec().size();
  sampler.draw = make_pool_draw(model, options.pool);
  sampler.ctree.qmc.threads = options.threads;  // the C-tree's cut search, on the feature workers' cores
  const FeatureFn features = [&](const std::vector<std::vector<double>>& unit) {
    std::vector<FeatureVector> out(unit.size());
    std::vector<size_t> missing;  // the draws whose features are not known
    for (size_t i = 0; i < unit.size(); ++i) {
      if (options.known_features) {
        const auto known = options.known_features->find(unit[i]);
        if (known != options.known_features->end()) {
          out[i] = known->second;
          continue;
        }
      }
      missing.push_back(i);
    }
    constexpr size_t kChunk = 64;  // cancel is checked between chunks
    for (size_t start = 0; start < missing.size(); start += kChunk) {
      if (cancel && cancel->load()) throw CancelledError("sampling cancelled");
      const size_t end = std::min(missing.size(), start + kChunk);
      std::vector<Params> raw;
      for (size_t i = start; i < end; ++i) raw.push_back(model.spec().denormalize(unit[missing[i]]));
      std::vector<FeatureVector> computed = extract_features(model, raw, options.features, options.threads);
      for (size_t i = start; i < end; ++i) out[missing[i]] = std::move(computed[i - start]);
      if (batch_progress) batch_progress(end, missing.size());
    }
    return out;
  };
  const FeatureDistanceFn distance = [&](const FeatureVector& a, const FeatureVector& b) {
    return double(extractor->distance(a, b));
  };
  const SamplerResult result = run_ctree_sampler(sampler, features, distance, progress, cancel);
  Dataset d = make_dataset(result, sampler, model.name(), model.spec().hash(),
                           {extractor->layout(), options.features});
  d.prior = prior_name(options.pool.prior);
  d.kde_fraction = options.pool.kde_fraction;
  d.kde_landmarks = options.pool.landmarks_path;
  return {std::move(d), result.selected_spread, result.pool_spread};
}

}  // namespace procspace
