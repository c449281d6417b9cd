// A trained bundle together with its procedural model: latent point -> params -> mesh, params -> nearest
// latent point (Yumer et al. 2015, Figure 5a: the decoder half generates, the encoder half locates).
// Immutable after open(), so worker threads share one instance.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "procspace/models/procedural_model.hpp"
#include "procspace/train/bundle.hpp"
#include "procspace/train/latent_navigator.hpp"

namespace procspace::train {

// How far the model decoded from encode(p) is from p, in normalized parameter units.
struct Reconstruction {
  Eigen::VectorXf latent;           // encode(p), clamped to the latent box
  std::vector<double> unit_params;  // decode(latent), normalized
  double rms = 0.0;                 // root mean square of the per-parameter differences
  double max_abs = 0.0;             // largest single difference
  std::string worst_param;          // the parameter with that difference
};

class ModelSpace {
 public:
  // Reads and validates the bundle, finds its registered model and checks that the bundle was trained on
  // this build's spec. Throws IoError / FormatError / ValidationError / ParamError saying what is wrong.
  static std::shared_ptr<const ModelSpace> open(const std::string& bundle_dir);
  ModelSpace(Bundle bundle, std::string bundle_dir);  // same checks as open()

  const std::string& bundle_dir() const { return dir_; }
  const Bundle& bundle() const { return bundle_; }
  const ProceduralModel& model() const { return *model_; }
  const ParamSpec& spec() const { return model_->spec(); }
  const LatentBox& box() const { return box_; }
  int dimensions() const { return box_.dimensions(); }

  std::vector<double> decode_unit(const Eigen::VectorXf& z) const;     // normalized params in [0,1]
  Params decode(const Eigen::VectorXf& z) const;                       // raw params
  Mesh generate(const Params& raw) const;                              // the rule set
  Eigen::VectorXf encode_unit(const std::vector<double>& unit) const;  // clamped to the box
  // encode(raw) as `procspace encode` computes it (with the shape's features for a params+features bundle),
  // clamped to the box. Throws ParamError for params outside the spec, Error when features cannot be made.
  Eigen::VectorXf encode_shape(const Params& raw) const;
  Reconstruction reconstruct(const std::vector<double>& unit) const;

 private:
  Bundle bundle_;
  std::string dir_;
  const ProceduralModel* model_ = nullptr;
  LatentBox box_;
};

}  // namespace procspace::train
