// Dataset folders (sampling/dataset.hpp load_dataset): the input is manifest.json, params.npy and
// features.npy, separated by fuzz::kFileSeparator (a missing part is a missing file).
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/sampling/dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string dir = fuzz::reset_scratch("dataset");
  const char* names[] = {"manifest.json", "params.npy", "features.npy"};
  const auto parts = fuzz::split_files(data, size, 3);
  for (size_t i = 0; i < parts.size(); ++i) fuzz::write_bytes(dir + "/" + names[i], parts[i]);
  std::optional<Dataset> dataset;
  fuzz::expect_only_procspace_errors([&] { dataset = load_dataset(dir); });
  if (dataset) dataset->validate();  // what the loader returns is valid: a throw here is a finding
  return 0;
}
