#include "procspace/models/mesh.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>  // Vector3f::cross

#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace {

const Material& material(Part part) {
  static const Material kMaterials[kPartCount] = {
      {"body", {0.80f, 0.55f, 0.35f}}, {"panel", {0.35f, 0.55f, 0.80f}},  {"rod", {0.55f, 0.55f, 0.58f}},
      {"base", {0.45f, 0.30f, 0.20f}}, {"handle", {0.75f, 0.70f, 0.30f}}, {"bark", {0.40f, 0.28f, 0.18f}},
      {"leaf", {0.30f, 0.62f, 0.22f}},
  };
  const int i = static_cast<int>(part);
  if (i < 0 || i >= kPartCount) throw ValidationError(fmt::format("unknown part id {}", i));
  return kMaterials[i];
}

void Mesh::validate() const {
  if (normals.size() != positions.size())
    throw ValidationError(
        fmt::format("mesh has {} normals for {} positions", normals.size(), positions.size()));
  if (parts.size() != triangles.size())
    throw ValidationError(
        fmt::format("mesh has {} part ids for {} triangles", parts.size(), triangles.size()));
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!positions[i].allFinite()) throw ValidationError(fmt::format("position {} is not finite", i));
    if (!normals[i].allFinite() || std::abs(normals[i].norm() - 1.0f) > 1e-3f)
      throw ValidationError(fmt::format("normal {} is not a finite unit vector", i));
  }
  const int n = static_cast<int>(positions.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const Eigen::Vector3i& tri = triangles[t];
    for (int k = 0; k < 3; ++k)
      if (tri[k] < 0 || tri[k] >= n)
        throw ValidationError(fmt::format("triangle {} index {} outside [0, {})", t, tri[k], n));
    if (static_cast<int>(parts[t]) >= kPartCount)
      throw ValidationError(fmt::format("triangle {} has unknown part id {}", t, static_cast<int>(parts[t])));
  }
}

void Mesh::append(const Mesh& other) {
  const int offset = static_cast<int>(positions.size());
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  normals.insert(normals.end(), other.normals.begin(), other.normals.end());
  for (const Eigen::Vector3i& t : other.triangles) triangles.push_back(t.array() + offset);
  parts.insert(parts.end(), other.parts.begin(), other.parts.end());
}

std::pair<Eigen::Vector3f, Eigen::Vector3f> Mesh::bounds() const {
  if (positions.empty()) return {Eigen::Vector3f::Zero(), Eigen::Vector3f::Zero()};
  Eigen::Vector3f lo = positions[0], hi = positions[0];
  for (const Eigen::Vector3f& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return {lo, hi};
}

void Mesh::compute_normals() {
  normals.assign(positions.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& t : triangles) {
    const Eigen::Vector3f n = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    for (int k = 0; k < 3; ++k) normals[t[k]] += n;  // |n| = 2 * area: area weighting
  }
  for (Eigen::Vector3f& n : normals) {
    const float len = n.norm();
    n = len > 1e-20f ? Eigen::Vector3f(n / len) : Eigen::Vector3f::UnitY();
  }
}

}  // namespace procspace
