// Where the C-tree sampler's pool comes from (issue 12), and the whole `procspace sample` run: draws from the
// model's design prior (or uniform), optionally mixed with draws from the KDE of a landmark set (Talton 2009
// §6: the density of good designs), their features, then the C-tree subsampling loop -> a Dataset.
#pragma once
#include <Eigen/Core>
#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/dataset.hpp"
#include "procspace/sampling/sampler.hpp"

namespace procspace {

struct PoolSource {
  Prior prior = Prior::kDesign;
  double kde_fraction = 0.0;  // share of pool draws taken from the KDE of `landmarks` instead of the prior
  Eigen::MatrixXd landmarks =
      {};  // N by P, normalized (LandmarkStore::normalized); needed when kde_fraction > 0
  std::string landmarks_path = {};        // where they came from, recorded in the dataset
  void validate(size_t dimension) const;  // throws ValidationError naming the field
};

// Pool sample seed s -> normalized params: a KDE draw with probability kde_fraction (a coin of its own
// stream), else spec().normalize(model.random(s, prior)) (uniform: unit_params_from_seed(s), exactly).
// Deterministic per seed; keeps a reference to the model.
DrawFn make_pool_draw(const ProceduralModel& model, const PoolSource& source);

// Features of pool draws computed elsewhere (shards of the pool, docs/SCALING.md), by their normalized
// params.
using KnownFeatures = std::map<std::vector<double>, FeatureVector>;

struct SampleOptions {
  SamplerOptions sampler;  // dimension and draw are set from the model and `pool`
  PoolSource pool;
  FeatureOptions features;
  int threads = 2;                                // feature extraction workers, and the C-tree's threads
  const KnownFeatures* known_features = nullptr;  // a draw found here is not extracted again
};

// Pool draws first .. first + count - 1 as the sampler draws them (draw k: make_pool_draw of
// sample_seed(options.sampler.seed, k)) with their features: one shard of the pool's features.
struct PoolFeatures {
  std::vector<std::vector<double>> params;  // normalized, in draw order
  std::vector<FeatureVector> features;
};
PoolFeatures pool_features(const ProceduralModel& model, const SampleOptions& options, size_t first,
                           size_t count);
// Called with (shapes described, shapes in this batch) while a batch's features are computed.
using BatchProgressFn = std::function<void(size_t done, size_t total)>;

struct SampleResult {
  Dataset dataset;
  SetSpread selected_spread, pool_spread;  // of the N kept, and of the first N drawn (SamplerResult)
};
// Runs the sampler on `model` with features from make_feature_extractor(model.name(), options.features).
// Throws CancelledError (nothing returned) when *cancel is set, ValidationError for bad options.
SampleResult sample_dataset(const ProceduralModel& model, const SampleOptions& options,
                            const ProgressFn& progress = {}, const BatchProgressFn& batch_progress = {},
                            const std::atomic<bool>* cancel = nullptr);

}  // namespace procspace
