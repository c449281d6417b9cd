// The plain matrices the autoencoder trains on: normalized params p and shape features f, one row per sample.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "procspace/features/feature_options.hpp"

namespace procspace::train {

using RowMatrixF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct TrainingData {
  std::string model;               // procedural model name, e.g. "containers"
  std::string spec_hash;           // ParamSpec::hash() of that model
  RowMatrixF params;               // #samples by |p|, normalized to [0,1]
  RowMatrixF features;             // #samples by |f| (may have 0 columns for a params-only run)
  FeatureSource feature_source{};  // the Dataset's (read_training_data)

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
// features.npy) into TrainingData with the dataset's feature source. Validates it. Throws IoError /
// FormatError naming the file.
TrainingData read_training_data(const std::string& dir);

}  // namespace procspace::train
