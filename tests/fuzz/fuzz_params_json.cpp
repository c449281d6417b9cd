// Params JSON (models/params_io.hpp) and the strict JSON reader under it (models/json_read.hpp).
#include "fuzz_support.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/params_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  fuzz::expect_only_procspace_errors([&] { parse_json(text, "fuzz"); });
  fuzz::expect_only_procspace_errors([&] { parse_params_json(text, "fuzz"); });
  return 0;
}
