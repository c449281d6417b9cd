// Random weights for a bundle whose model, inputs and architecture are set: tests that need a bundle but no
// training run (explorer, latent quality). Deterministic per seed; validates the result.
#pragma once
#include <cmath>
#include <random>
#include <string>

#include "procspace/models/procedural_model.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::testing {

inline void fill_random_weights(train::Bundle& b, uint64_t seed) {
  using train::Activation;
  const train::Architecture& a = b.architecture;
  b.input_mean = Eigen::VectorXf::Constant(a.input_dim(), 0.5f);
  b.input_scale = Eigen::VectorXf::Constant(a.input_dim(), 0.3f);
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  auto layer = [&](int in, int out, Activation act) {
    train::DenseLayer l;
    l.weight = Eigen::MatrixXf::NullaryExpr(out, in, [&] { return normal(rng) / std::sqrt(float(in)); });
    l.bias = Eigen::VectorXf::NullaryExpr(out, [&] { return 0.1f * normal(rng); });
    l.activation = act;
    return l;
  };
  b.encoder = {layer(a.input_dim(), a.h1, Activation::kTanh), layer(a.h1, a.h2, Activation::kTanh),
               layer(a.h2, a.code, Activation::kTanh)};
  b.decoder = {layer(a.code, a.h2, Activation::kTanh), layer(a.h2, a.h1, Activation::kTanh),
               layer(a.h1, a.input_dim(), Activation::kLinear)};
  b.latent_min = Eigen::VectorXf::Constant(a.code, -0.8f);
  b.latent_max = Eigen::VectorXf::Constant(a.code, 0.8f);
  b.history.push_back({"finetune", 1, 1.0, -1.0});
  b.validate();
}

// A small untrained bundle for the Containers model (random weights, params-only inputs), so explorer and
// train tests need no training run; write_test_bundle writes it to a folder.
inline train::Bundle make_test_bundle(uint64_t seed = 7) {
  const ParamSpec& spec = model("containers").spec();
  train::Bundle b;
  b.model = "containers";
  b.spec_hash = spec.hash();
  b.inputs = train::InputMode::kParams;
  b.denoise = train::DenoiseMode::kNone;
  b.architecture = train::Architecture::from_input(int(spec.size()), 0, 3);
  fill_random_weights(b, seed);
  return b;
}

inline std::string write_test_bundle(const std::string& dir, uint64_t seed = 7) {
  train::write_bundle(make_test_bundle(seed), dir);
  return dir;
}

}  // namespace procspace::testing
