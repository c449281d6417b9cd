// Feature CSV (features/params_csv.hpp), read as each model: every row it returns is a valid shape.
#include "fuzz_support.hpp"
#include "procspace/features/params_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string text = fuzz::as_string(data, size);
  for (const std::string& name : model_names()) {
    const ProceduralModel& m = model(name);
    fuzz::expect_only_procspace_errors([&] {
      const std::vector<Params> rows = parse_params_csv(m, text, "fuzz");
      if (rows.empty()) __builtin_trap();
      for (const Params& row : rows) {
        try {
          m.spec().validate(row);
        } catch (const Error&) {
          __builtin_trap();  // the reader returned a shape its model refuses
        }
      }
    });
  }
  return 0;
}
