// Mesh-building primitives shared by the rule sets: swept tubes, extruded polygons, quads.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "procspace/models/mesh.hpp"

namespace procspace {

// A frame along a swept path: centre, and two unit axes spanning the cross-section plane.
struct Ring {
  Eigen::Vector3f center;
  Eigen::Vector3f u;  // unit, in the cross-section plane
  Eigen::Vector3f v;  // unit, in the cross-section plane, u x v along the path
  float radius_u = 1.0f;
  float radius_v = 1.0f;
};

// Sweeps a closed cross-section of `sides` vertices along rings (>= 2) into `out`, with caps at both ends
// when cap_start / cap_end. Ring i vertex j sits at center + cos(a_j) r_u u + sin(a_j) r_v v,
// a_j = 2 pi j / sides + twist_i (radians). Topology depends only on rings.size() and sides.
void add_tube(const std::vector<Ring>& rings, int sides, Part part, Mesh& out, bool cap_start = true,
              bool cap_end = true, const std::vector<float>& twist = {});

// Sweeps rings whose cross-section points are given explicitly (each ring: `sides` points, CCW around the
// path direction): for generalized cylinders with non-circular sections.
void add_loft(const std::vector<std::vector<Eigen::Vector3f>>& sections, Part part, Mesh& out, bool cap_start,
              bool cap_end);

// Planar quad a,b,c,d (CCW seen from outside) as two triangles with a flat normal.
void add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
              const Eigen::Vector3f& d, Part part, Mesh& out);

// Closed box between the 8 corners of a hexahedron: bottom face b0..b3 and top face t0..t3, both CCW seen
// from above (+Y). Flat-shaded (separate vertices per face).
void add_hexahedron(const std::array<Eigen::Vector3f, 4>& bottom, const std::array<Eigen::Vector3f, 4>& top,
                    Part part, Mesh& out);

// Two unit vectors perpendicular to dir (unit), continuous in dir away from dir = -ref.
std::pair<Eigen::Vector3f, Eigen::Vector3f> perpendicular_frame(const Eigen::Vector3f& dir);

}  // namespace procspace
