// Helpers shared by the mesh readers and writers of mesh_io_{obj,ply,glb}.cpp.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "procspace/models/mesh.hpp"

namespace procspace::mesh_io {

std::optional<Part> part_from_name(std::string_view name);
// Readers finish through here: the mesh they built must pass Mesh::validate, reported as a format problem.
Mesh checked(Mesh mesh, const std::string& path);
// A normal read from a file, rescaled to unit length when another tool wrote it slightly off.
std::optional<Eigen::Vector3f> unit_normal(const Eigen::Vector3f& n);
std::vector<Part> parts_used(const Mesh& mesh);  // in Part order
// The next blank-separated token of line, which is advanced past it; empty at the end.
std::string_view next_token(std::string_view& line);
long parse_long(std::string_view token, const std::string& where);  // throws FormatError naming `where`

}  // namespace procspace::mesh_io
