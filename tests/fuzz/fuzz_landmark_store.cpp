// Landmark stores (sampling/kde/landmark_store.hpp), opened read-only from the input as an SQLite file and
// listed for each model.
#include "fuzz_support.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string path = fuzz::reset_scratch("landmarks") + "/landmarks.sqlite";
  fuzz::write_bytes(path, {reinterpret_cast<const char*>(data), size});
  fuzz::expect_only_procspace_errors([&] {
    kde::LandmarkStore store(path, kde::StoreAccess::kReadOnly);
    for (const char* name : {"containers", "trees"}) {
      const ProceduralModel& m = model(name);
      fuzz::expect_only_procspace_errors([&] { store.normalized(m); });
    }
  });
  return 0;
}
