// Mesh export (OBJ+MTL, binary PLY, glTF 2.0 binary) and import for round trips. Writers are atomic.
#pragma once
#include <string>

#include "procspace/models/mesh.hpp"

namespace procspace {

// Writes by extension (.obj, .ply, .glb). OBJ also writes FILE.mtl beside it. Throws IoError / Error.
void write_mesh(const Mesh& mesh, const std::string& path);
void write_obj(const Mesh& mesh, const std::string& path);  // + path with .mtl
void write_ply(const Mesh& mesh, const std::string& path);  // binary little endian, part as a face property
void write_glb(const Mesh& mesh, const std::string& path);  // one primitive per part, PBR materials

// Readers for the formats above (what our writers produce); throw FormatError naming the problem.
Mesh read_obj(const std::string& path);
Mesh read_ply(const std::string& path);
Mesh read_glb(const std::string& path);
Mesh read_mesh(const std::string& path);

}  // namespace procspace
