#include "containers_mesh.hpp"

#include <cassert>
#include <cmath>

namespace procspace::containers {
namespace {

void add_triangle(int a, int b, int c, Part part, Mesh& out) {
  out.triangles.emplace_back(a, b, c);
  out.parts.push_back(part);
}

// Quads between consecutive rings; ring i + 1 of the last band is ring (i + 1) % rings when wrap.
void add_bands(int base, int rings, int sides, bool wrap, Part part, Mesh& out) {
  const int bands = wrap ? rings : rings - 1;
  for (int i = 0; i < bands; ++i) {
    const int lo = base + i * sides, hi = base + ((i + 1) % rings) * sides;
    for (int j = 0; j < sides; ++j) {
      const int k = (j + 1) % sides;
      const int a = lo + j, b = lo + k, c = hi + k, d = hi + j;
      add_triangle(a, c, b, part, out);
      add_triangle(a, d, c, part, out);
    }
  }
}

}  // namespace

void add_swept_solid(const std::vector<Eigen::Vector3f>& grid, int sides,
                     const std::optional<Eigen::Vector3f>& start_apex,
                     const std::optional<Eigen::Vector3f>& end_apex, Part part, Mesh& out) {
  assert(sides >= 3 && grid.size() % sides == 0 && grid.size() >= 2 * static_cast<size_t>(sides));
  const int rings = static_cast<int>(grid.size()) / sides;
  const int base = static_cast<int>(out.positions.size());
  out.positions.insert(out.positions.end(), grid.begin(), grid.end());
  add_bands(base, rings, sides, false, part, out);

  const int first = base, last = base + (rings - 1) * sides;
  if (start_apex) {
    const int apex = static_cast<int>(out.positions.size());
    out.positions.push_back(*start_apex);
    for (int j = 0; j < sides; ++j) add_triangle(apex, first + j, first + (j + 1) % sides, part, out);
  } else {
    for (int j = 1; j + 1 < sides; ++j) add_triangle(first, first + j, first + j + 1, part, out);
  }
  if (end_apex) {
    const int apex = static_cast<int>(out.positions.size());
    out.positions.push_back(*end_apex);
    for (int j = 0; j < sides; ++j) add_triangle(apex, last + (j + 1) % sides, last + j, part, out);
  } else {
    for (int j = 1; j + 1 < sides; ++j) add_triangle(last, last + j + 1, last + j, part, out);
  }
}

void add_swept_loop(const std::vector<Eigen::Vector3f>& grid, int sides, Part part, Mesh& out) {
  assert(sides >= 3 && grid.size() % sides == 0 && grid.size() >= 3 * static_cast<size_t>(sides));
  const int base = static_cast<int>(out.positions.size());
  out.positions.insert(out.positions.end(), grid.begin(), grid.end());
  add_bands(base, static_cast<int>(grid.size()) / sides, sides, true, part, out);
}

void append_section(const Eigen::Vector3f& center, const Eigen::Vector3f& u, const Eigen::Vector3f& v,
                    float r_u, float r_v, int sides, std::vector<Eigen::Vector3f>& section) {
  for (int j = 0; j < sides; ++j) {
    const float a = 2.0f * static_cast<float>(M_PI) * static_cast<float>(j) / static_cast<float>(sides);
    section.push_back(center + std::cos(a) * r_u * u + std::sin(a) * r_v * v);
  }
}

}  // namespace procspace::containers
