// Study files (study/study.hpp parse_study): a study parsed validates and its JSON reads back.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/study/study.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  std::optional<study::Study> parsed;
  fuzz::expect_only_procspace_errors([&] { parsed = study::parse_study(text, "fuzz"); });
  if (!parsed) return 0;
  parsed->validate();  // a throw here is a finding
  study::parse_study(study::to_json(*parsed), "round trip");
  return 0;
}
