// Triangle mesh with per-triangle part ids: the output of every procedural model.
#pragma once
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace procspace {

// Part of a shape; each has a fixed material (name and base colour) used by every exporter and renderer.
enum class Part : uint8_t { kBody, kPanel, kRod, kBase, kHandle, kBark, kLeaf };
inline constexpr int kPartCount = 7;

struct Material {
  const char* name;
  std::array<float, 3> color;  // linear RGB in [0,1]
};
const Material& material(Part part);

struct Mesh {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;    // one per position, unit length
  std::vector<Eigen::Vector3i> triangles;  // counter-clockwise seen from outside
  std::vector<Part> parts;                 // one per triangle

  size_t vertex_count() const { return positions.size(); }
  size_t triangle_count() const { return triangles.size(); }
  bool empty() const { return triangles.empty(); }
  // Throws ValidationError saying what is wrong: sizes, indices, NaN, non-unit normals.
  void validate() const;
  // Appends other, offsetting its indices.
  void append(const Mesh& other);
  // Axis-aligned bounds (min, max); zero box for an empty mesh.
  std::pair<Eigen::Vector3f, Eigen::Vector3f> bounds() const;
  // Area-weighted vertex normals from the triangles (replaces normals).
  void compute_normals();
};

}  // namespace procspace
