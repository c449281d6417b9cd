// Texton dictionaries (features/textons.hpp read_texton_dictionary), on the input written to a file.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/features/textons.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string path = fuzz::reset_scratch("textons") + "/textons.json";
  fuzz::write_bytes(path, {reinterpret_cast<const char*>(data), size});
  std::optional<TextonDictionary> dictionary;
  fuzz::expect_only_procspace_errors([&] { dictionary = read_texton_dictionary(path); });
  if (dictionary) dictionary->validate();  // what the reader returns is valid: a throw here is a finding
  return 0;
}
