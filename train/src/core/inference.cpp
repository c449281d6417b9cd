// The torch-free forward passes of bundle.hpp (Eigen), and the feature options a bundle's inputs need.
#include <fmt/format.h>

#include <algorithm>

#include "procspace/models/error.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::train {
namespace {

RowMatrixF apply(const DenseLayer& layer, const RowMatrixF& x) {
  RowMatrixF y = (x * layer.weight.transpose()).rowwise() + layer.bias.transpose();
  if (layer.activation == Activation::kTanh) y = y.array().tanh();
  return y;
}

}  // namespace

FeatureOptions feature_options_for_encode(const Bundle& bundle) {
  FeatureOptions options;                   // version 1 (no layout): the defaults it assumed
  options.write_texton_dictionary = false;  // a loader never writes
  if (bundle.feature_source.options) {
    options = *bundle.feature_source.options;
    options.write_texton_dictionary = false;
  }
  if (bundle.feature_source.options || bundle.feature_source.layout.empty()) return options;
  throw Error(fmt::format(
      "bundle for '{}' stores a feature layout of {} blocks ('{}', ...) but not the feature "
      "options that give it; its features cannot be recomputed",
      bundle.model, bundle.feature_source.layout.size(), bundle.feature_source.layout.front().name));
}

void check_feature_layout(const Bundle& bundle, const std::vector<FeatureBlock>& layout) {
  const std::vector<FeatureBlock>& stored = bundle.feature_source.layout;
  if (stored.empty()) {
    size_t width = 0;
    for (const FeatureBlock& b : layout) width += b.size;
    if (width != static_cast<size_t>(bundle.architecture.feature_dim))
      throw Error(fmt::format("the feature options give {} features, the bundle was trained on {}", width,
                              bundle.architecture.feature_dim));
    return;
  }
  for (size_t k = 0; k < std::max(stored.size(), layout.size()); ++k) {
    const auto describe = [](const std::vector<FeatureBlock>& l, size_t i) {
      return i < l.size() ? fmt::format("'{}' at {} ({} values)", l[i].name, l[i].offset, l[i].size)
                          : std::string("nothing");
    };
    if (k >= stored.size() || k >= layout.size() || stored[k].name != layout[k].name ||
        stored[k].offset != layout[k].offset || stored[k].size != layout[k].size)
      throw Error(fmt::format("feature block {} is {}, the bundle was trained with {}", k,
                              describe(layout, k), describe(stored, k)));
  }
}

RowMatrixF decode_params(const Bundle& bundle, const RowMatrixF& latent) {
  if (latent.cols() != bundle.architecture.code)
    throw Error(fmt::format("decode: latent points have {} coordinates, the bundle has {}", latent.cols(),
                            bundle.architecture.code));
  const int p = bundle.architecture.param_dim;
  const RowMatrixF h2 = apply(bundle.decoder[0], latent);
  const RowMatrixF h1 = apply(bundle.decoder[1], h2);
  const DenseLayer& out = bundle.decoder[2];
  RowMatrixF y = (h1 * out.weight.topRows(p).transpose()).rowwise() + out.bias.head(p).transpose();
  y = (y.array().rowwise() * bundle.input_scale.head(p).transpose().array()).rowwise() +
      bundle.input_mean.head(p).transpose().array();
  return y.cwiseMax(0.0f).cwiseMin(1.0f);
}

Eigen::VectorXf decode_params(const Bundle& bundle, const Eigen::VectorXf& latent) {
  if (latent.size() != bundle.architecture.code)
    throw Error(fmt::format("decode: latent point has {} coordinates, the bundle has {}", latent.size(),
                            bundle.architecture.code));
  const int p = bundle.architecture.param_dim;
  const DenseLayer& l0 = bundle.decoder[0];
  const DenseLayer& l1 = bundle.decoder[1];
  const DenseLayer& l2 = bundle.decoder[2];
  const Eigen::VectorXf h2 = (l0.weight * latent + l0.bias).array().tanh();
  const Eigen::VectorXf h1 = (l1.weight * h2 + l1.bias).array().tanh();
  const Eigen::VectorXf y = l2.weight.topRows(p) * h1 + l2.bias.head(p);
  return (y.array() * bundle.input_scale.head(p).array() + bundle.input_mean.head(p).array())
      .cwiseMax(0.0f)
      .cwiseMin(1.0f);
}

RowMatrixF standardize_inputs(const Bundle& bundle, const TrainingData& data) {
  const int p = bundle.architecture.param_dim, f = bundle.architecture.feature_dim;
  if (data.params.cols() != p || (f > 0 && data.features.cols() != f))
    throw Error(fmt::format("data has {} params and {} features; the bundle expects {} and {}",
                            data.params.cols(), data.features.cols(), p, f));
  RowMatrixF x(data.size(), p + f);
  x.leftCols(p) = data.params;
  if (f > 0) x.rightCols(f) = data.features;
  return (x.rowwise() - bundle.input_mean.transpose()).array().rowwise() /
         bundle.input_scale.transpose().array();
}

RowMatrixF reconstruct_standardized(const Bundle& bundle, const RowMatrixF& standardized_inputs) {
  if (standardized_inputs.cols() != bundle.architecture.input_dim())
    throw Error(fmt::format("reconstruct: {} input columns, the bundle has {}", standardized_inputs.cols(),
                            bundle.architecture.input_dim()));
  RowMatrixF x = standardized_inputs;
  for (const DenseLayer& l : bundle.encoder) x = apply(l, x);
  for (const DenseLayer& l : bundle.decoder) x = apply(l, x);
  return x;
}

RowMatrixF encode(const Bundle& bundle, const RowMatrixF& params, const RowMatrixF& features) {
  const int p = bundle.architecture.param_dim, f = bundle.architecture.feature_dim;
  TrainingData data{bundle.model,
                    bundle.spec_hash,
                    params,
                    f > 0 ? (features.size() > 0 ? features
                                                 : RowMatrixF(bundle.input_mean.tail(f).transpose().replicate(
                                                       params.rows(), 1)))
                          : RowMatrixF(),
                    {}};
  if (params.cols() != p)
    throw Error(fmt::format("encode: {} params given, the bundle has {}", params.cols(), p));
  RowMatrixF x = standardize_inputs(bundle, data);
  for (const DenseLayer& l : bundle.encoder) x = apply(l, x);
  return x;
}

}  // namespace procspace::train
