// PLACEHOLDER: replaced by the real exporters.
#include "procspace/models/mesh_io.hpp"
#include "procspace/models/error.hpp"
namespace procspace {
void write_mesh(const Mesh&, const std::string&) { throw Error("not implemented"); }
}  // namespace procspace
