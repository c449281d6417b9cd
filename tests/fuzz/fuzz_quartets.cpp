// Quartet files (sampling/quartets.hpp): every quartet parsed validates against its labels.
#include "fuzz_support.hpp"
#include "procspace/sampling/quartets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  LabeledQuartets parsed;
  bool ok = false;
  fuzz::expect_only_procspace_errors([&] {
    parsed = parse_quartets(text, "fuzz");
    ok = true;
  });
  if (ok)
    for (const Quartet& q : parsed.quartets) q.validate(parsed.labels.size());  // a throw here is a finding
  return 0;
}
