// Bundles (train/bundle.hpp read_bundle): the input is manifest.json and weights.bin, separated by
// fuzz::kFileSeparator. A bundle read must validate and decode its latent box's centre.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/train/bundle.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string dir = fuzz::reset_scratch("bundle");
  const char* names[] = {"manifest.json", "weights.bin"};
  const auto parts = fuzz::split_files(data, size, 2);
  for (size_t i = 0; i < parts.size(); ++i) fuzz::write_bytes(dir + "/" + names[i], parts[i]);
  std::optional<train::Bundle> bundle;
  fuzz::expect_only_procspace_errors([&] { bundle = train::read_bundle(dir); });
  if (!bundle) return 0;
  bundle->validate();  // a throw here is a finding
  const Eigen::VectorXf centre = (bundle->latent_min + bundle->latent_max) / 2.0f;
  train::decode_params(*bundle, centre);
  return 0;
}
