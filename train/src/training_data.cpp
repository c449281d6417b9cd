#include "procspace/train/training_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "procspace/models/error.hpp"

namespace procspace::train {

bool same_layout(const std::vector<FeatureBlock>& a, const std::vector<FeatureBlock>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const FeatureBlock& x, const FeatureBlock& y) {
    return x.name == y.name && x.offset == y.offset && x.size == y.size;
  });
}

std::vector<FeatureBlock> expected_feature_layout(const std::string& model, const FeatureOptions& options) {
  // Mirrors features/src/feature_extractor.cpp (make_feature_extractor); the test compares the two.
  const auto bins = static_cast<size_t>(options.shape_context.bins());
  std::vector<FeatureBlock> layout;
  if (model != "trees" || options.tree_features == TreeFeatures::kLightField) {
    for (int v = 0; v < options.views; ++v)
      layout.push_back({fmt::format("view{}.shape_context", v), static_cast<size_t>(v) * bins, bins});
  } else {
    layout.push_back({"front.shape_context", 0, bins});
    layout.push_back({"front.textons", bins, static_cast<size_t>(options.textons.textons)});
  }
  return layout;
}

std::optional<FeatureOptions> infer_feature_options(const std::string& model,
                                                    const std::vector<FeatureBlock>& layout) {
  if (layout.empty()) return std::nullopt;
  FeatureOptions options;
  const bool front = layout.front().name.rfind("front.", 0) == 0;
  if (model == "trees")
    options.tree_features = front ? TreeFeatures::kFrontRender : TreeFeatures::kLightField;
  if (front) {
    if (layout.size() != 2) return std::nullopt;
    options.textons.textons = static_cast<int>(layout[1].size);
  } else {
    options.views = static_cast<int>(layout.size());
  }
  try {
    options.validate();
  } catch (const Error&) {
    return std::nullopt;
  }
  if (!same_layout(expected_feature_layout(model, options), layout)) return std::nullopt;
  return options;
}

void FeatureSource::validate(const std::string& model, int feature_dim) const {
  size_t width = 0;
  for (const FeatureBlock& b : layout) {
    if (b.offset != width)
      throw ValidationError(fmt::format("feature block '{}' starts at {}, expected {} (blocks back to back)",
                                        b.name, b.offset, width));
    width += b.size;
  }
  if (!layout.empty() && width != static_cast<size_t>(feature_dim))
    throw ValidationError(
        fmt::format("feature layout covers {} columns, there are {} features", width, feature_dim));
  if (!options) return;
  if (layout.empty()) throw ValidationError("feature options are given without a feature layout");
  try {
    options->validate();
  } catch (const Error& e) {
    throw ValidationError(fmt::format("feature options: {}", e.what()));
  }
  if (!same_layout(expected_feature_layout(model, *options), layout))
    throw ValidationError(fmt::format(
        "feature options give {} blocks of {} '{}' features, not the stored layout ({} "
        "blocks starting with '{}')",
        expected_feature_layout(model, *options).size(), model,
        expected_feature_layout(model, *options).front().name, layout.size(), layout.front().name));
}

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
  feature_source.validate(model, static_cast<int>(features.cols()));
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
