#include "procspace/train/training_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "procspace/models/error.hpp"

namespace procspace::train {

void TrainingData::validate() const {
  if (params.rows() == 0 || params.cols() == 0)
    throw ValidationError(fmt::format("training data has {} samples and {} params; both must be > 0",
                                      params.rows(), params.cols()));
  if (features.cols() > 0 && features.rows() != params.rows())
    throw ValidationError(
        fmt::format("training data has {} param rows but {} feature rows", params.rows(), features.rows()));
  for (Eigen::Index i = 0; i < params.rows(); ++i)
    for (Eigen::Index j = 0; j < params.cols(); ++j) {
      const float v = params(i, j);
      if (!std::isfinite(v) || v < 0.0f || v > 1.0f)
        throw ValidationError(fmt::format("params[{}][{}] = {} is not a normalized value in [0,1]", i, j, v));
    }
  for (Eigen::Index i = 0; i < features.rows(); ++i)
    for (Eigen::Index j = 0; j < features.cols(); ++j)
      if (!std::isfinite(features(i, j)))
        throw ValidationError(fmt::format("features[{}][{}] is {}", i, j, features(i, j)));
  feature_source.validate(model, static_cast<size_t>(features.cols()));
}

TrainingData select_rows(const TrainingData& data, const std::vector<Eigen::Index>& rows) {
  TrainingData out{
      data.model, data.spec_hash, RowMatrixF(static_cast<Eigen::Index>(rows.size()), data.params.cols()),
      RowMatrixF(data.features.cols() > 0 ? static_cast<Eigen::Index>(rows.size()) : 0, data.features.cols()),
      data.feature_source};
  for (size_t k = 0; k < rows.size(); ++k) {
    const auto r = static_cast<Eigen::Index>(k);
    out.params.row(r) = data.params.row(rows[k]);
    if (data.features.cols() > 0) out.features.row(r) = data.features.row(rows[k]);
  }
  return out;
}

TrainingData make_synthetic_data(Eigen::Index samples, Eigen::Index param_dim, Eigen::Index feature_dim,
                                 uint64_t seed, Eigen::Index latent_dim) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  TrainingData data{"synthetic", "0000000000000000", RowMatrixF(samples, param_dim),
                    RowMatrixF(samples, feature_dim)};
  // Params depend smoothly on `latent_dim` hidden factors plus a little independent jitter.
  RowMatrixF mixing(latent_dim, param_dim);
  for (Eigen::Index k = 0; k < mixing.size(); ++k) mixing.data()[k] = unit(rng) * 2.0f - 1.0f;
  for (Eigen::Index i = 0; i < samples; ++i) {
    Eigen::RowVectorXf z(latent_dim);
    for (Eigen::Index k = 0; k < latent_dim; ++k) z(k) = unit(rng);
    for (Eigen::Index j = 0; j < param_dim; ++j) {
      const float s = (z * mixing.col(j))(0) / static_cast<float>(latent_dim);
      const float v = 0.5f + 0.4f * std::sin(3.0f * s + static_cast<float>(j)) + 0.05f * (unit(rng) - 0.5f);
      data.params(i, j) = std::clamp(v, 0.0f, 1.0f);
    }
    // Features: smooth nonlinear functions (sines and products) of the params.
    for (Eigen::Index j = 0; j < feature_dim; ++j) {
      const float a = data.params(i, j % param_dim), b = data.params(i, (3 * j + 1) % param_dim);
      data.features(i, j) = std::sin(2.0f * a + 0.1f * static_cast<float>(j)) * b + a * a;
    }
  }
  return data;
}

}  // namespace procspace::train
