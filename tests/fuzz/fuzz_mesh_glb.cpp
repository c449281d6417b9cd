// The .glb mesh reader (models/mesh_io.hpp), on the input written to a file.
#include <optional>

#include "fuzz_support.hpp"
#include "procspace/models/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace procspace;
  const std::string path = fuzz::reset_scratch("mesh") + "/input.glb";
  fuzz::write_bytes(path, {reinterpret_cast<const char*>(data), size});
  std::optional<Mesh> mesh;
  fuzz::expect_only_procspace_errors([&] { mesh = read_glb(path); });
  if (mesh) mesh->validate();  // what a reader returns is valid: a throw here is a finding
  return 0;
}
