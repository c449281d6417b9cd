#include "procspace/train/model_space.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "procspace/models/error.hpp"
#include "procspace/train/latent_quality.hpp"

namespace procspace::train {

std::shared_ptr<const ModelSpace> ModelSpace::open(const std::string& bundle_dir) {
  return std::make_shared<const ModelSpace>(read_bundle(bundle_dir), bundle_dir);
}

ModelSpace::ModelSpace(Bundle bundle, std::string bundle_dir)
    : bundle_(std::move(bundle)), dir_(std::move(bundle_dir)) {
  bundle_.validate();
  model_ = &procspace::model(bundle_.model);
  const std::string hash = model_->spec().hash();
  if (bundle_.spec_hash != hash)
    throw FormatError(fmt::format(
        "bundle {} was trained on a '{}' spec with hash {}, but this build's '{}' spec has hash {}: the "
        "parameters changed since training, retrain the bundle",
        dir_, bundle_.model, bundle_.spec_hash, bundle_.model, hash));
  if (bundle_.architecture.param_dim != static_cast<int>(model_->spec().size()))
    throw FormatError(fmt::format("bundle {} decodes {} params, the '{}' model has {}", dir_,
                                  bundle_.architecture.param_dim, bundle_.model, model_->spec().size()));
  box_ = {bundle_.latent_min, bundle_.latent_max};
  box_.validate();
}

std::vector<double> ModelSpace::decode_unit(const Eigen::VectorXf& z) const {
  return spec().normalize(decode(z));
}

Params ModelSpace::decode(const Eigen::VectorXf& z) const {
  return decode_design(bundle_, z);
}

Mesh ModelSpace::generate(const Params& raw) const {
  return model_->generate(raw);
}

Eigen::VectorXf ModelSpace::encode_unit(const std::vector<double>& unit) const {
  if (unit.size() != spec().size())
    throw ParamError(fmt::format("encode: {} params given, the '{}' model has {}", unit.size(), bundle_.model,
                                 spec().size()));
  RowMatrixF row(1, static_cast<Eigen::Index>(unit.size()));
  for (size_t i = 0; i < unit.size(); ++i) row(0, static_cast<Eigen::Index>(i)) = static_cast<float>(unit[i]);
  const RowMatrixF z = encode(bundle_, row);
  return box_.clamp(z.row(0).transpose());
}

Eigen::VectorXf ModelSpace::encode_shape(const Params& raw) const {
  spec().validate(raw);
  const RowMatrixF z = encode_shapes(bundle_, {raw});
  return box_.clamp(z.row(0).transpose());
}

Reconstruction ModelSpace::reconstruct(const std::vector<double>& unit) const {
  Reconstruction r;
  r.latent = encode_unit(unit);
  r.unit_params = decode_unit(r.latent);
  double sum = 0.0;
  for (size_t i = 0; i < unit.size(); ++i) {
    const double d = std::abs(r.unit_params[i] - unit[i]);
    sum += d * d;
    if (d > r.max_abs || r.worst_param.empty()) {
      r.max_abs = d;
      r.worst_param = spec()[i].name;
    }
  }
  r.rms = unit.empty() ? 0.0 : std::sqrt(sum / double(unit.size()));
  return r;
}

}  // namespace procspace::train
