// Closed, index-shared swept solids for the Containers rule set: every piece is a closed 2-manifold whose
// topology depends only on the section count and size, never on parameter values.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "procspace/models/mesh.hpp"

namespace procspace::containers {

// Sweeps grid (rings x sides points, ring-major) into a closed solid appended to out (normals left to the
// caller's compute_normals). Each ring winds clockwise seen from the path's far end (for a path along +Y:
// angle a at (cos a, *, sin a) in (x, z)); the path may turn back (an outer wall going up, an inner wall
// going down). An end with an apex is closed by a fan to it (a pyramid); without one, by a fan from the
// ring's first point (for a planar convex ring). Triangles face outward: counter-clockwise seen from outside.
void add_swept_solid(const std::vector<Eigen::Vector3f>& grid, int sides,
                     const std::optional<Eigen::Vector3f>& start_apex,
                     const std::optional<Eigen::Vector3f>& end_apex, Part part, Mesh& out);

// Like add_swept_solid, but the last ring connects back to the first (a closed loop such as a torus).
void add_swept_loop(const std::vector<Eigen::Vector3f>& grid, int sides, Part part, Mesh& out);

// Appends to section the `sides` points center + cos(a) r_u u + sin(a) r_v v, a = 2 pi j / sides; with
// u x v = -(path direction) the section winds as add_swept_solid expects.
void append_section(const Eigen::Vector3f& center, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
                    float r_u, float r_v, int sides, std::vector<Eigen::Vector3f>& section);

}  // namespace procspace::containers
