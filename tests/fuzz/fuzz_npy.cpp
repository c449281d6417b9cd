// .npy files (models/npy.hpp): both value policies.
#include <cmath>
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/models/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string bytes = fuzz::as_string(data, size);
  std::optional<NpyArray> any;
  fuzz::expect_only_procspace_errors([&] { any = decode_npy(bytes, "fuzz", NpyValues::kAny); });
  if (any) any->validate();  // a decoded array is consistent: a throw here is a finding
  std::optional<NpyArray> finite;
  fuzz::expect_only_procspace_errors([&] { finite = decode_npy(bytes, "fuzz", NpyValues::kFinite); });
  if (finite)
    for (float v : finite->data)
      if (!std::isfinite(v)) __builtin_trap();  // kFinite let a NaN or inf through
  return 0;
}
