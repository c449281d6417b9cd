#include "procspace/models/geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace procspace {
namespace {

Eigen::Vector3f unit_or(const Eigen::Vector3f& v, const Eigen::Vector3f& fallback) {
  const float n = v.norm();
  return n > 1e-12f ? Eigen::Vector3f(v / n) : fallback;
}

// Fan cap over a closed polygon, facing along its winding normal (or against it when reverse).
void add_cap(const std::vector<Eigen::Vector3f>& ring, bool reverse, Part part, Mesh& out) {
  Eigen::Vector3f center = Eigen::Vector3f::Zero(), newell = Eigen::Vector3f::Zero();
  const size_t n = ring.size();
  for (size_t j = 0; j < n; ++j) {
    center += ring[j];
    newell += ring[j].cross(ring[(j + 1) % n]);
  }
  center /= static_cast<float>(n);
  const Eigen::Vector3f normal =
      unit_or(reverse ? Eigen::Vector3f(-newell) : newell, Eigen::Vector3f::UnitY());
  const int base = static_cast<int>(out.positions.size());
  out.positions.push_back(center);
  out.normals.push_back(normal);
  for (size_t j = 0; j < n; ++j) {
    out.positions.push_back(ring[j]);
    out.normals.push_back(normal);
  }
  for (int j = 0; j < static_cast<int>(n); ++j) {
    const int a = base + 1 + j, b = base + 1 + (j + 1) % static_cast<int>(n);
    out.triangles.emplace_back(reverse ? Eigen::Vector3i(base, b, a) : Eigen::Vector3i(base, a, b));
    out.parts.push_back(part);
  }
}

}  // namespace

std::pair<Eigen::Vector3f, Eigen::Vector3f> perpendicular_frame(const Eigen::Vector3f& dir) {
  // Minimal rotation taking +Y to dir (continuous except at dir = -Y), applied to +Z and +X.
  const Eigen::Vector3f d = unit_or(dir, Eigen::Vector3f::UnitY());
  const Eigen::Quaternionf q = Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitY(), d);
  return {q * Eigen::Vector3f::UnitZ(), q * Eigen::Vector3f::UnitX()};
}

void add_loft(const std::vector<std::vector<Eigen::Vector3f>>& sections, Part part, Mesh& out, bool cap_start,
              bool cap_end) {
  if (sections.size() < 2 || sections[0].size() < 3) return;
  const int sides = static_cast<int>(sections[0].size());
  Mesh side;
  for (const auto& s : sections) side.positions.insert(side.positions.end(), s.begin(), s.end());
  for (int i = 0; i + 1 < static_cast<int>(sections.size()); ++i) {
    for (int j = 0; j < sides; ++j) {
      const int a = i * sides + j, b = i * sides + (j + 1) % sides;
      const int c = b + sides, d = a + sides;
      side.triangles.emplace_back(a, b, c);
      side.triangles.emplace_back(a, c, d);
      side.parts.push_back(part);
      side.parts.push_back(part);
    }
  }
  side.compute_normals();
  out.append(side);
  if (cap_start) add_cap(sections.front(), true, part, out);
  if (cap_end) add_cap(sections.back(), false, part, out);
}

void add_tube(const std::vector<Ring>& rings, int sides, Part part, Mesh& out, bool cap_start, bool cap_end,
              const std::vector<float>& twist) {
  std::vector<std::vector<Eigen::Vector3f>> sections(rings.size());
  for (size_t i = 0; i < rings.size(); ++i) {
    const Ring& r = rings[i];
    const float t = twist.empty() ? 0.0f : twist[i];
    sections[i].resize(sides);
    for (int j = 0; j < sides; ++j) {
      const float a = 2.0f * static_cast<float>(M_PI) * static_cast<float>(j) / static_cast<float>(sides) + t;
      sections[i][j] = r.center + std::cos(a) * r.radius_u * r.u + std::sin(a) * r.radius_v * r.v;
    }
  }
  add_loft(sections, part, out, cap_start, cap_end);
}

void add_quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
              const Eigen::Vector3f& d, Part part, Mesh& out) {
  const Eigen::Vector3f n = unit_or((c - a).cross(d - b), Eigen::Vector3f::UnitY());
  const int base = static_cast<int>(out.positions.size());
  for (const Eigen::Vector3f* p : {&a, &b, &c, &d}) {
    out.positions.push_back(*p);
    out.normals.push_back(n);
  }
  out.triangles.emplace_back(base, base + 1, base + 2);
  out.triangles.emplace_back(base, base + 2, base + 3);
  out.parts.push_back(part);
  out.parts.push_back(part);
}

void add_hexahedron(const std::array<Eigen::Vector3f, 4>& bottom, const std::array<Eigen::Vector3f, 4>& top,
                    Part part, Mesh& out) {
  add_quad(top[0], top[1], top[2], top[3], part, out);
  add_quad(bottom[3], bottom[2], bottom[1], bottom[0], part, out);
  for (int i = 0; i < 4; ++i) {
    const int k = (i + 1) % 4;
    add_quad(bottom[i], bottom[k], top[k], top[i], part, out);
  }
}

}  // namespace procspace
