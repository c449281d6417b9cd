// Bundles (train/bundle.hpp read_bundle): the input is manifest.json and weights.bin, separated by
// fuzz::kFileSeparator. Each input is read twice: as given, and with the manifest's weights size and FNV-1a
// checksum set to match weights.bin, so that mutated weights get past the checksum to the tensor checks.
#include <nlohmann/json.hpp>
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/train/bundle.hpp"

namespace {

using namespace procspace;

std::string fnv1a64(std::string_view bytes) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char ch : bytes) h = (h ^ ch) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

void read_and_use(const std::string& manifest, std::string_view weights, bool has_weights) {
  const std::string dir = fuzz::reset_scratch("bundle");
  fuzz::write_bytes(dir + "/manifest.json", manifest);
  if (has_weights) fuzz::write_bytes(dir + "/weights.bin", weights);
  std::optional<train::Bundle> bundle;
  fuzz::expect_only_procspace_errors([&] { bundle = train::read_bundle(dir); });
  if (!bundle) return;
  bundle->validate();  // a throw here is a finding
  const Eigen::VectorXf centre = (bundle->latent_min + bundle->latent_max) / 2.0f;
  train::decode_params(*bundle, centre);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = fuzz::split_files(data, size, 2);
  const std::string_view weights = parts.size() > 1 ? parts[1] : std::string_view();
  read_and_use(std::string(parts[0]), weights, parts.size() > 1);

  nlohmann::json manifest = nlohmann::json::parse(parts[0], nullptr, false);
  if (manifest.is_object() && manifest.contains("weights") && manifest["weights"].is_object()) {
    manifest["weights"]["bytes"] = weights.size();
    manifest["weights"]["fnv1a64"] = fnv1a64(weights);
    read_and_use(manifest.dump(), weights, parts.size() > 1);
  }
  return 0;
}
