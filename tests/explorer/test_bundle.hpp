// A small untrained bundle for the Containers model (random weights, params-only inputs), written to a
// folder, so explorer tests need no training run.
#pragma once
#include <string>

#include "common/random_bundle.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::explorer::testing {

inline train::Bundle make_test_bundle(uint64_t seed = 7) {
  const ParamSpec& spec = model("containers").spec();
  train::Bundle b;
  b.model = "containers";
  b.spec_hash = spec.hash();
  b.inputs = train::InputMode::kParams;
  b.denoise = train::DenoiseMode::kNone;
  b.architecture = train::Architecture::from_input(int(spec.size()), 0, 3);
  procspace::testing::fill_random_weights(b, seed);
  return b;
}

inline std::string write_test_bundle(const std::string& dir, uint64_t seed = 7) {
  train::write_bundle(make_test_bundle(seed), dir);
  return dir;
}

}  // namespace procspace::explorer::testing
