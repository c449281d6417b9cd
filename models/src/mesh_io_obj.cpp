// OBJ + MTL: one group and material per part, v i paired with vn i.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <string_view>

#include "mesh_io_detail.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/mesh_io.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

using namespace mesh_io;

std::string mtl_path_for(const std::string& obj_path) {
  return fs::path(obj_path).replace_extension(".mtl").string();
}

float parse_float(std::string_view token, const std::string& where) {
  float value = 0.0f;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value))
    throw FormatError(fmt::format("{}: '{}' is not a finite number", where, token));
  return value;
}

// OBJ index (1-based, or negative = relative to the end) -> 0-based, range-checked.
int obj_index(std::string_view token, size_t count, const char* kind, const std::string& where) {
  const long i = parse_long(token, where);
  const long n = static_cast<long>(count);
  const long zero_based = i > 0 ? i - 1 : n + i;
  if (i == 0 || zero_based < 0 || zero_based >= n)
    throw FormatError(fmt::format("{}: {} index {} outside the {} defined so far", where, kind, i, n));
  return static_cast<int>(zero_based);
}

Eigen::Vector3f parse_vec3(std::string_view& rest, const std::string& where) {
  Eigen::Vector3f v;
  for (int k = 0; k < 3; ++k) {
    const std::string_view t = next_token(rest);
    if (t.empty()) throw FormatError(fmt::format("{}: expected 3 coordinates", where));
    v[k] = parse_float(t, where);
  }
  return v;
}

}  // namespace

void write_obj(const Mesh& mesh, const std::string& path) {
  mesh.validate();
  const std::string mtl_path = mtl_path_for(path);
  const std::vector<Part> used = parts_used(mesh);

  fmt::memory_buffer mtl;
  fmt::format_to(std::back_inserter(mtl), "# ProcSpace materials, one per part\n");
  for (Part p : used) {
    const Material& m = material(p);
    fmt::format_to(std::back_inserter(mtl), "\nnewmtl {}\nKa 0 0 0\nKd {} {} {}\nKs 0 0 0\nd 1\nillum 1\n",
                   m.name, m.color[0], m.color[1], m.color[2]);
  }

  fmt::memory_buffer obj;
  auto out = std::back_inserter(obj);
  fmt::format_to(out, "# ProcSpace mesh: +Y up, metres; {} vertices, {} triangles\nmtllib {}\n",
                 mesh.vertex_count(), mesh.triangle_count(), fs::path(mtl_path).filename().string());
  // Shortest round-trip float formatting: reading back gives the same bits.
  for (const Eigen::Vector3f& p : mesh.positions) fmt::format_to(out, "v {} {} {}\n", p.x(), p.y(), p.z());
  for (const Eigen::Vector3f& n : mesh.normals) fmt::format_to(out, "vn {} {} {}\n", n.x(), n.y(), n.z());
  for (Part p : used) {
    fmt::format_to(out, "g {0}\nusemtl {0}\n", material(p).name);
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      if (mesh.parts[t] != p) continue;
      const Eigen::Vector3i& f = mesh.triangles[t];
      fmt::format_to(out, "f {0}//{0} {1}//{1} {2}//{2}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
  }
  write_file_atomically(mtl_path, fmt::to_string(mtl));
  write_file_atomically(path, fmt::to_string(obj));
}

Mesh read_obj(const std::string& path) {
  const std::string text = read_file(path);
  std::vector<Eigen::Vector3f> v, vn;
  struct Corner {
    int v, vn;  // vn = -1: none
  };
  std::vector<std::array<Corner, 3>> faces;
  std::vector<Part> face_parts;
  std::optional<Part> current;
  size_t line_no = 0;
  for (size_t pos = 0; pos < text.size();) {
    const size_t eol = std::min(text.find('\n', pos), text.size());
    std::string_view rest(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const std::string where = fmt::format("'{}' line {}", path, line_no);
    const std::string_view key = next_token(rest);
    if (key.empty() || key[0] == '#') continue;
    if (key == "v") {
      v.push_back(parse_vec3(rest, where));  // a 4th (w) or colour values are ignored
    } else if (key == "vn") {
      const Eigen::Vector3f n = parse_vec3(rest, where);
      const auto unit = unit_normal(n);
      if (!unit) throw FormatError(fmt::format("{}: normal has zero length", where));
      vn.push_back(*unit);
    } else if (key == "usemtl") {
      const std::string_view name = next_token(rest);
      current = part_from_name(name);
      if (!current) throw FormatError(fmt::format("{}: material '{}' is not a ProcSpace part", where, name));
    } else if (key == "f") {
      if (!current) throw FormatError(fmt::format("{}: face before any usemtl", where));
      std::vector<Corner> poly;
      for (std::string_view t = next_token(rest); !t.empty(); t = next_token(rest)) {
        const size_t s1 = t.find('/');
        Corner c{obj_index(t.substr(0, s1), v.size(), "vertex", where), -1};
        if (s1 != std::string_view::npos) {
          const size_t s2 = t.find('/', s1 + 1);
          if (s2 != std::string_view::npos && s2 + 1 < t.size())
            c.vn = obj_index(t.substr(s2 + 1), vn.size(), "normal", where);
        }
        poly.push_back(c);
      }
      if (poly.size() < 3)
        throw FormatError(fmt::format("{}: face has {} vertices, need 3", where, poly.size()));
      for (size_t k = 1; k + 1 < poly.size(); ++k) {  // fan-triangulate polygons
        faces.push_back({poly[0], poly[k], poly[k + 1]});
        face_parts.push_back(*current);
      }
    } else if (key != "vt" && key != "g" && key != "o" && key != "s" && key != "mtllib") {
      throw FormatError(fmt::format("{}: unsupported statement '{}'", where, key));
    }
  }

  Mesh mesh;
  mesh.parts = std::move(face_parts);
  // Our writer pairs v i with vn i: keep the vertex order then; otherwise make one vertex per (v, vn) pair.
  const bool paired = v.size() == vn.size() && std::all_of(faces.begin(), faces.end(), [](const auto& f) {
                        return std::all_of(f.begin(), f.end(), [](const Corner& c) { return c.v == c.vn; });
                      });
  const bool all_normals = std::all_of(faces.begin(), faces.end(), [](const auto& f) {
    return std::all_of(f.begin(), f.end(), [](const Corner& c) { return c.vn >= 0; });
  });
  if (paired) {
    mesh.positions = std::move(v);
    mesh.normals = std::move(vn);
    for (const auto& f : faces) mesh.triangles.emplace_back(f[0].v, f[1].v, f[2].v);
  } else {
    std::map<std::pair<int, int>, int> index;
    for (const auto& f : faces) {
      Eigen::Vector3i tri;
      for (int k = 0; k < 3; ++k) {
        const auto [it, added] =
            index.try_emplace({f[k].v, f[k].vn}, static_cast<int>(mesh.positions.size()));
        if (added) {
          mesh.positions.push_back(v[f[k].v]);
          mesh.normals.push_back(f[k].vn >= 0 ? vn[f[k].vn] : Eigen::Vector3f::UnitY());
        }
        tri[k] = it->second;
      }
      mesh.triangles.push_back(tri);
    }
    if (!all_normals) mesh.compute_normals();
  }
  return checked(std::move(mesh), path);
}

}  // namespace procspace
