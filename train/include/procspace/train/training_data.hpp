// The plain matrices the autoencoder trains on: normalized params p and shape features f, one row per sample.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"

namespace procspace::train {

using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// How the feature columns were computed, so `procspace encode` can compute them the same way.
struct FeatureSource {
  std::vector<FeatureBlock> layout{};       // the extractor's blocks; empty when unknown (synthetic)
  std::optional<FeatureOptions> options{};  // options that reproduce `layout`; unset when unknown
  // Throws ValidationError: blocks not back to back from 0, layout width != feature_dim, options without a
  // layout, options invalid or giving another layout for `model` (expected_feature_layout).
  void validate(const std::string& model, int feature_dim) const;
};

// FeatureExtractor::layout() of make_feature_extractor(model, options), without building the extractor (the
// Trees 2D path would learn textons): "view<i>.shape_context" blocks, or front shape context then textons.
std::vector<FeatureBlock> expected_feature_layout(const std::string& model, const FeatureOptions& options);
// FeatureOptions{} with the views, tree features and texton count the layout shows, if their
// expected_feature_layout is exactly `layout`; nullopt otherwise (e.g. non-default shape-context bins).
std::optional<FeatureOptions> infer_feature_options(const std::string& model,
                                                    const std::vector<FeatureBlock>& layout);
bool same_layout(const std::vector<FeatureBlock>& a, const std::vector<FeatureBlock>& b);

struct TrainingData {
  std::string model;               // procedural model name, e.g. "containers"
  std::string spec_hash;           // ParamSpec::hash() of that model
  RowMatrixF params;               // #samples by |p|, normalized to [0,1]
  RowMatrixF features;             // #samples by |f| (may have 0 columns for a params-only run)
  FeatureSource feature_source{};  // from the Dataset's feature layout (read_training_data)

  Eigen::Index size() const { return params.rows(); }
  // Throws ValidationError: row counts differ, no samples, no params, NaN/inf, params outside [0,1], a
  // feature source that does not fit the feature columns.
  void validate() const;
};

// Rows `rows` of data, in that order (for folds and validation splits).
TrainingData select_rows(const TrainingData& data, const std::vector<Eigen::Index>& rows);

// Synthetic data for tests and benchmarks: params uniform in [0,1] (seeded), features a smooth nonlinear
// function of a few of them (sines and products), so a 3D bottleneck can explain most of the variance.
TrainingData make_synthetic_data(Eigen::Index samples, Eigen::Index param_dim, Eigen::Index feature_dim,
                                 uint64_t seed, Eigen::Index latent_dim = 3);

}  // namespace procspace::train

namespace procspace::train {

// Reads a Dataset folder (sampling/dataset.hpp load_dataset: manifest.json, params.npy normalized params,
// features.npy) into TrainingData; the feature source is the manifest's feature_layout with the options
// infer_feature_options finds for it. Validates it. Throws IoError / FormatError naming the file.
TrainingData read_training_data(const std::string& dir);

}  // namespace procspace::train
