#include "procspace/models/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>

#include "little_endian.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

// Header-only use of tinygltf: geometry and materials only, so no image codec is compiled in or linked.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

namespace fs = std::filesystem;

namespace procspace {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

std::optional<Part> part_from_name(std::string_view name) {
  for (int i = 0; i < kPartCount; ++i)
    if (name == material(static_cast<Part>(i)).name) return static_cast<Part>(i);
  return std::nullopt;
}

// Readers finish through here: the mesh they built must pass Mesh::validate, reported as a format problem.
Mesh checked(Mesh mesh, const std::string& path) {
  try {
    mesh.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("'{}': {}", path, e.what()));
  }
  return mesh;
}

// A normal read from a file, rescaled to unit length when another tool wrote it slightly off.
std::optional<Eigen::Vector3f> unit_normal(const Eigen::Vector3f& n) {
  const float len = n.norm();
  if (!std::isfinite(len) || len < 1e-12f) return std::nullopt;
  if (std::abs(len - 1.0f) <= 1e-6f) return n;
  return Eigen::Vector3f(n / len);
}

// ---- OBJ + MTL ----

std::string mtl_path_for(const std::string& obj_path) {
  return fs::path(obj_path).replace_extension(".mtl").string();
}

std::vector<Part> parts_used(const Mesh& mesh) {
  std::array<bool, kPartCount> used{};
  for (Part p : mesh.parts) used[static_cast<int>(p)] = true;
  std::vector<Part> out;
  for (int i = 0; i < kPartCount; ++i)
    if (used[i]) out.push_back(static_cast<Part>(i));
  return out;
}

std::string_view next_token(std::string_view& line) {
  const size_t start = line.find_first_not_of(" \t\r");
  if (start == std::string_view::npos) {
    line = {};
    return {};
  }
  const size_t end = line.find_first_of(" \t\r", start);
  const std::string_view token =
      line.substr(start, end == std::string_view::npos ? line.size() - start : end - start);
  line = end == std::string_view::npos ? std::string_view{} : line.substr(end);
  return token;
}

float parse_float(std::string_view token, const std::string& where) {
  float value = 0.0f;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value))
    throw FormatError(fmt::format("{}: '{}' is not a finite number", where, token));
  return value;
}

long parse_long(std::string_view token, const std::string& where) {
  long value = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size())
    throw FormatError(fmt::format("{}: '{}' is not an integer", where, token));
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

// ---- binary PLY ----

namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<PlyType> ply_type(std::string_view name) {
  static const std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kNames)
    if (n == name) return t;
  return std::nullopt;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool ply_is_integer(PlyType t) {
  return t != PlyType::kFloat32 && t != PlyType::kFloat64;
}

double ply_value(PlyType t, const char* p) {
  switch (t) {
    case PlyType::kInt8:
      return get_le<int8_t>(p);
    case PlyType::kUint8:
      return get_le<uint8_t>(p);
    case PlyType::kInt16:
      return get_le<int16_t>(p);
    case PlyType::kUint16:
      return get_le<uint16_t>(p);
    case PlyType::kInt32:
      return get_le<int32_t>(p);
    case PlyType::kUint32:
      return get_le<uint32_t>(p);
    case PlyType::kFloat32:
      return get_le<float>(p);
    case PlyType::kFloat64:
      return get_le<double>(p);
  }
  return 0.0;
}

struct PlyProperty {
  std::string name;
  PlyType type;
  std::optional<PlyType> list_count;  // set for list properties
};

struct PlyElement {
  std::string name;
  size_t count = 0;
  std::vector<PlyProperty> properties;
};

// Bounds-checked cursor over the binary body of a PLY file.
class PlyCursor {
 public:
  PlyCursor(const std::string& bytes, size_t pos, const std::string& path)
      : bytes_(bytes), pos_(pos), path_(path) {}
  double read(PlyType t, const char* element, size_t row, const std::string& property) {
    const size_t n = ply_size(t);
    if (bytes_.size() - pos_ < n)
      throw FormatError(fmt::format("'{}': truncated in {} {} property '{}'", path_, element, row, property));
    const double value = ply_value(t, bytes_.data() + pos_);
    pos_ += n;
    return value;
  }
  size_t remaining() const { return bytes_.size() - pos_; }

 private:
  const std::string& bytes_;
  size_t pos_;
  const std::string& path_;
};

}  // namespace

void write_ply(const Mesh& mesh, const std::string& path) {
  mesh.validate();
  std::string out = fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment ProcSpace mesh: +Y up, metres\n"
      "comment part ids: 0 body, 1 panel, 2 rod, 3 base, 4 handle, 5 bark, 6 leaf\n"
      "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face {}\nproperty list uchar int vertex_indices\nproperty uchar part\nend_header\n",
      mesh.vertex_count(), mesh.triangle_count());
  out.reserve(out.size() + mesh.vertex_count() * 24 + mesh.triangle_count() * 14);
  for (size_t i = 0; i < mesh.vertex_count(); ++i) {
    for (int k = 0; k < 3; ++k) put_le<float>(out, mesh.positions[i][k]);
    for (int k = 0; k < 3; ++k) put_le<float>(out, mesh.normals[i][k]);
  }
  for (size_t t = 0; t < mesh.triangle_count(); ++t) {
    put_le<uint8_t>(out, 3);
    for (int k = 0; k < 3; ++k) put_le<int32_t>(out, mesh.triangles[t][k]);
    put_le<uint8_t>(out, static_cast<uint8_t>(mesh.parts[t]));
  }
  write_file_atomically(path, out);
}

Mesh read_ply(const std::string& path) {
  const std::string bytes = read_file(path);
  const std::string_view kEnd = "end_header\n";
  const size_t end = bytes.find(kEnd);
  if (bytes.rfind("ply\n", 0) != 0)
    throw FormatError(fmt::format("'{}': not a PLY file (no 'ply' magic)", path));
  if (end == std::string::npos) throw FormatError(fmt::format("'{}': PLY header has no end_header", path));

  std::vector<PlyElement> elements;
  bool format_seen = false;
  size_t line_no = 1;
  for (size_t pos = 4; pos < end;) {
    const size_t eol = bytes.find('\n', pos);
    std::string_view rest(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const std::string where = fmt::format("'{}' header line {}", path, line_no);
    const std::string_view key = next_token(rest);
    if (key == "comment" || key == "obj_info" || key.empty()) continue;
    if (key == "format") {
      const std::string_view fmt_name = next_token(rest), version = next_token(rest);
      if (fmt_name != "binary_little_endian" || version != "1.0")
        throw FormatError(fmt::format("{}: format '{} {}' unsupported (binary_little_endian 1.0 only)", where,
                                      fmt_name, version));
      format_seen = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(next_token(rest));
      const long count = parse_long(next_token(rest), where);
      if (count < 0) throw FormatError(fmt::format("{}: negative element count", where));
      e.count = static_cast<size_t>(count);
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) throw FormatError(fmt::format("{}: property before any element", where));
      PlyProperty prop;
      std::string_view type_name = next_token(rest);
      if (type_name == "list") {
        const std::string_view count_name = next_token(rest);
        prop.list_count = ply_type(count_name);
        if (!prop.list_count || !ply_is_integer(*prop.list_count))
          throw FormatError(fmt::format("{}: bad list count type '{}'", where, count_name));
        type_name = next_token(rest);
      }
      const auto type = ply_type(type_name);
      if (!type) throw FormatError(fmt::format("{}: unknown property type '{}'", where, type_name));
      prop.type = *type;
      prop.name = std::string(next_token(rest));
      if (prop.name.empty()) throw FormatError(fmt::format("{}: property has no name", where));
      elements.back().properties.push_back(std::move(prop));
    } else {
      throw FormatError(fmt::format("{}: unknown header keyword '{}'", where, key));
    }
  }
  if (!format_seen) throw FormatError(fmt::format("'{}': PLY header has no format line", path));
  if (elements.size() != 2 || elements[0].name != "vertex" || elements[1].name != "face")
    throw FormatError(fmt::format("'{}': expected elements 'vertex' then 'face'", path));

  const PlyElement& ve = elements[0];
  std::array<int, 6> slot;  // x y z nx ny nz -> property index, -1 when absent
  slot.fill(-1);
  static const char* kVertexNames[6] = {"x", "y", "z", "nx", "ny", "nz"};
  size_t row_size = 0;
  for (size_t i = 0; i < ve.properties.size(); ++i) {
    const PlyProperty& p = ve.properties[i];
    if (p.list_count) throw FormatError(fmt::format("'{}': vertex property '{}' is a list", path, p.name));
    row_size += ply_size(p.type);
    for (int k = 0; k < 6; ++k)
      if (p.name == kVertexNames[k]) slot[k] = static_cast<int>(i);
  }
  for (int k = 0; k < 3; ++k)
    if (slot[k] < 0)
      throw FormatError(fmt::format("'{}': vertex property '{}' missing", path, kVertexNames[k]));
  const bool has_normals = slot[3] >= 0 && slot[4] >= 0 && slot[5] >= 0;
  const PlyElement& fe = elements[1];
  int index_prop = -1, part_prop = -1;
  for (size_t i = 0; i < fe.properties.size(); ++i) {
    const PlyProperty& p = fe.properties[i];
    if (p.name == "vertex_indices" || p.name == "vertex_index") {
      if (!p.list_count || !ply_is_integer(p.type))
        throw FormatError(fmt::format("'{}': face property '{}' must be an integer list", path, p.name));
      index_prop = static_cast<int>(i);
    } else if (p.name == "part") {
      if (p.list_count || !ply_is_integer(p.type))
        throw FormatError(fmt::format("'{}': face property 'part' must be an integer scalar", path));
      part_prop = static_cast<int>(i);
    }
  }
  if (index_prop < 0) throw FormatError(fmt::format("'{}': face property 'vertex_indices' missing", path));

  PlyCursor cur(bytes, end + kEnd.size(), path);
  if (ve.count > cur.remaining() / std::max<size_t>(row_size, 1))
    throw FormatError(fmt::format("'{}': truncated: {} vertices do not fit in the file", path, ve.count));
  Mesh mesh;
  mesh.positions.resize(ve.count);
  mesh.normals.resize(ve.count, Eigen::Vector3f::UnitY());
  std::array<double, 6> values{};
  for (size_t i = 0; i < ve.count; ++i) {
    for (size_t j = 0; j < ve.properties.size(); ++j) {
      const double x = cur.read(ve.properties[j].type, "vertex", i, ve.properties[j].name);
      for (int k = 0; k < 6; ++k)
        if (slot[k] == static_cast<int>(j)) values[k] = x;
    }
    mesh.positions[i] = Eigen::Vector3f(static_cast<float>(values[0]), static_cast<float>(values[1]),
                                        static_cast<float>(values[2]));
    if (has_normals) {
      const auto n = unit_normal(Eigen::Vector3f(static_cast<float>(values[3]), static_cast<float>(values[4]),
                                                 static_cast<float>(values[5])));
      if (!n) throw FormatError(fmt::format("'{}': vertex {} normal is zero or not finite", path, i));
      mesh.normals[i] = *n;
    }
  }
  if (fe.count > cur.remaining())
    throw FormatError(fmt::format("'{}': truncated: {} faces do not fit in the file", path, fe.count));
  const double n_vertices = static_cast<double>(ve.count);
  for (size_t f = 0; f < fe.count; ++f) {
    std::vector<int> poly;
    Part part = Part::kBody;
    for (size_t j = 0; j < fe.properties.size(); ++j) {
      const PlyProperty& p = fe.properties[j];
      if (!p.list_count) {
        const double x = cur.read(p.type, "face", f, p.name);
        if (static_cast<int>(j) == part_prop) {
          if (x < 0 || x >= kPartCount)
            throw FormatError(fmt::format("'{}': face {} has unknown part {}", path, f, x));
          part = static_cast<Part>(static_cast<int>(x));
        }
        continue;
      }
      const double count = cur.read(*p.list_count, "face", f, p.name);
      if (count < 0)
        throw FormatError(fmt::format("'{}': face {} has a negative '{}' count", path, f, p.name));
      if (count * static_cast<double>(ply_size(p.type)) > static_cast<double>(cur.remaining()))
        throw FormatError(fmt::format("'{}': truncated in face {} property '{}'", path, f, p.name));
      std::vector<int> items(static_cast<size_t>(count));
      for (int& item : items) {
        const double x = cur.read(p.type, "face", f, p.name);
        if (static_cast<int>(j) == index_prop && (x < 0 || x >= n_vertices))
          throw FormatError(fmt::format("'{}': face {} index {} outside [0, {})", path, f, x, ve.count));
        item = static_cast<int>(x);
      }
      if (static_cast<int>(j) == index_prop) poly = std::move(items);
    }
    if (poly.size() < 3)
      throw FormatError(fmt::format("'{}': face {} has {} vertices, need 3", path, f, poly.size()));
    for (size_t k = 1; k + 1 < poly.size(); ++k) {
      mesh.triangles.emplace_back(poly[0], poly[k], poly[k + 1]);
      mesh.parts.push_back(part);
    }
  }
  if (cur.remaining() != 0)
    throw FormatError(fmt::format("'{}': {} bytes after the last face", path, cur.remaining()));
  if (!has_normals) mesh.compute_normals();
  return checked(std::move(mesh), path);
}

// ---- glTF 2.0 binary ----

namespace {

int add_view(tinygltf::Model& model, std::string& bin, const std::string& data, int target) {
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = bin.size();  // every payload is a multiple of 4 bytes, so views stay 4-aligned
  view.byteLength = data.size();
  view.target = target;
  bin += data;
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, size_t count) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

// Elements of an accessor as floats (VEC3 FLOAT) or indices (SCALAR unsigned), bounds-checked.
class GlbAccessors {
 public:
  GlbAccessors(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {}

  std::vector<Eigen::Vector3f> vec3(int index, const char* what) const {
    const tinygltf::Accessor& a = accessor(index, what);
    if (a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || a.type != TINYGLTF_TYPE_VEC3)
      throw FormatError(fmt::format("'{}': accessor {} ({}) must be FLOAT VEC3", path_, index, what));
    const auto [base, stride] = locate(a, index, what, 12);
    std::vector<Eigen::Vector3f> out(a.count);
    for (size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < 3; ++k) out[i][k] = get_le<float>(base + i * stride + 4 * k);
    return out;
  }

  std::vector<uint32_t> indices(int index) const {
    const tinygltf::Accessor& a = accessor(index, "indices");
    size_t size = 0;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) size = 4;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) size = 2;
    if (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) size = 1;
    if (size == 0 || a.type != TINYGLTF_TYPE_SCALAR)
      throw FormatError(fmt::format("'{}': accessor {} (indices) must be an unsigned SCALAR", path_, index));
    const auto [base, stride] = locate(a, index, "indices", size);
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
      const char* p = base + i * stride;
      out[i] = size == 4 ? get_le<uint32_t>(p) : size == 2 ? get_le<uint16_t>(p) : get_le<uint8_t>(p);
    }
    return out;
  }

 private:
  const tinygltf::Accessor& accessor(int index, const char* what) const {
    if (index < 0 || static_cast<size_t>(index) >= model_.accessors.size())
      throw FormatError(fmt::format("'{}': {} accessor {} does not exist", path_, what, index));
    const tinygltf::Accessor& a = model_.accessors[index];
    if (a.sparse.isSparse)
      throw FormatError(fmt::format("'{}': accessor {} ({}) is sparse", path_, index, what));
    return a;
  }

  std::pair<const char*, size_t> locate(const tinygltf::Accessor& a, int index, const char* what,
                                        size_t element) const {
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model_.bufferViews.size())
      throw FormatError(fmt::format("'{}': accessor {} ({}) has no valid bufferView", path_, index, what));
    const tinygltf::BufferView& v = model_.bufferViews[a.bufferView];
    if (v.buffer < 0 || static_cast<size_t>(v.buffer) >= model_.buffers.size())
      throw FormatError(fmt::format("'{}': bufferView {} has no valid buffer", path_, a.bufferView));
    const std::vector<unsigned char>& data = model_.buffers[v.buffer].data;
    const size_t stride = v.byteStride ? v.byteStride : element;
    if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset)
      throw FormatError(fmt::format("'{}': bufferView {} runs past its buffer", path_, a.bufferView));
    const bool fits = stride >= element && a.byteOffset <= v.byteLength &&
                      (a.count == 0 || ((a.count - 1) <= v.byteLength / stride &&
                                        a.byteOffset + (a.count - 1) * stride + element <= v.byteLength));
    if (!fits)
      throw FormatError(
          fmt::format("'{}': accessor {} ({}) runs past bufferView {}", path_, index, what, a.bufferView));
    return {reinterpret_cast<const char*>(data.data()) + v.byteOffset + a.byteOffset, stride};
  }

  const tinygltf::Model& model_;
  const std::string& path_;
};

}  // namespace

void write_glb(const Mesh& mesh, const std::string& path) {
  mesh.validate();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "ProcSpace";
  std::string bin;
  tinygltf::Mesh gmesh;
  gmesh.name = "procspace";
  std::vector<int> local(mesh.vertex_count(), -1);
  for (Part part : parts_used(mesh)) {
    // One primitive per part, with only the vertices its triangles use.
    std::fill(local.begin(), local.end(), -1);
    std::string positions, normals, indices;
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    size_t vertices = 0, corners = 0;
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      if (mesh.parts[t] != part) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles[t][k];
        if (local[v] < 0) {
          local[v] = static_cast<int>(vertices++);
          const Eigen::Vector3f& p = mesh.positions[v];
          const Eigen::Vector3f n = mesh.normals[v].normalized();  // the validator wants unit length to ~1e-4
          for (int c = 0; c < 3; ++c) {
            put_le<float>(positions, p[c]);
            put_le<float>(normals, n[c]);
          }
          lo = lo.cwiseMin(p);
          hi = hi.cwiseMax(p);
        }
        put_le<uint32_t>(indices, static_cast<uint32_t>(local[v]));
        ++corners;
      }
    }
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    const int pos = add_accessor(model, add_view(model, bin, positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices);
    model.accessors[pos].minValues = {lo.x(), lo.y(), lo.z()};
    model.accessors[pos].maxValues = {hi.x(), hi.y(), hi.z()};
    prim.attributes["POSITION"] = pos;
    prim.attributes["NORMAL"] =
        add_accessor(model, add_view(model, bin, normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, vertices);
    prim.indices = add_accessor(model, add_view(model, bin, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, corners);

    const Material& m = material(part);
    tinygltf::Material gm;
    gm.name = m.name;
    gm.doubleSided = true;
    gm.pbrMetallicRoughness.baseColorFactor = {m.color[0], m.color[1], m.color[2], 1.0};
    gm.pbrMetallicRoughness.metallicFactor = 0.0;
    gm.pbrMetallicRoughness.roughnessFactor = 0.8;
    model.materials.push_back(gm);
    prim.material = static_cast<int>(model.materials.size()) - 1;
    gmesh.primitives.push_back(prim);
  }

  tinygltf::Node node;
  node.name = "procspace";
  if (!gmesh.primitives.empty()) {
    tinygltf::Buffer buffer;
    buffer.data.assign(bin.begin(), bin.end());
    model.buffers.push_back(std::move(buffer));
    model.meshes.push_back(std::move(gmesh));
    node.mesh = 0;
  }
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream stream;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, stream, false, true) || !stream)
    throw IoError(fmt::format("cannot encode '{}' as glTF binary", path));
  write_file_atomically(path, stream.str());
}

Mesh read_glb(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < 12 || bytes.compare(0, 4, "glTF") != 0)
    throw FormatError(fmt::format("'{}': not a glTF binary (no 'glTF' magic)", path));
  const uint32_t version = get_le<uint32_t>(bytes.data() + 4), length = get_le<uint32_t>(bytes.data() + 8);
  if (version != 2) throw FormatError(fmt::format("'{}': glTF binary version {} (need 2)", path, version));
  if (length != bytes.size())
    throw FormatError(fmt::format("'{}': header length {} but the file has {} bytes (truncated?)", path,
                                  length, bytes.size()));

  tinygltf::Model model;
  tinygltf::TinyGLTF gltf;
  std::string err, warn;
  if (!gltf.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                 static_cast<unsigned int>(bytes.size())))
    throw FormatError(fmt::format("'{}': invalid glTF: {}", path, err.empty() ? warn : err));

  const GlbAccessors accessors(model, path);
  Mesh mesh;
  for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
    for (size_t pi = 0; pi < model.meshes[mi].primitives.size(); ++pi) {
      const tinygltf::Primitive& prim = model.meshes[mi].primitives[pi];
      const std::string where = fmt::format("'{}' mesh {} primitive {}", path, mi, pi);
      if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1)
        throw FormatError(fmt::format("{}: mode {} is not TRIANGLES", where, prim.mode));
      if (prim.material < 0 || static_cast<size_t>(prim.material) >= model.materials.size())
        throw FormatError(fmt::format("{}: no material", where));
      const std::string& material_name = model.materials[prim.material].name;
      const auto part = part_from_name(material_name);
      if (!part)
        throw FormatError(fmt::format("{}: material '{}' is not a ProcSpace part", where, material_name));
      const auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) throw FormatError(fmt::format("{}: no POSITION attribute", where));
      Mesh piece;
      piece.positions = accessors.vec3(pos_it->second, "POSITION");
      const auto normal_it = prim.attributes.find("NORMAL");
      if (normal_it != prim.attributes.end()) {
        piece.normals = accessors.vec3(normal_it->second, "NORMAL");
        if (piece.normals.size() != piece.positions.size())
          throw FormatError(fmt::format("{}: {} normals for {} positions", where, piece.normals.size(),
                                        piece.positions.size()));
        for (size_t i = 0; i < piece.normals.size(); ++i) {
          const auto n = unit_normal(piece.normals[i]);
          if (!n) throw FormatError(fmt::format("{}: normal {} is zero or not finite", where, i));
          piece.normals[i] = *n;
        }
      }
      std::vector<uint32_t> idx;
      if (prim.indices >= 0) {
        idx = accessors.indices(prim.indices);
      } else {
        idx.resize(piece.positions.size());
        for (size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<uint32_t>(i);
      }
      if (idx.size() % 3 != 0)
        throw FormatError(fmt::format("{}: {} indices is not a multiple of 3", where, idx.size()));
      for (size_t i = 0; i < idx.size(); i += 3) {
        for (size_t k = 0; k < 3; ++k)
          if (idx[i + k] >= piece.positions.size())
            throw FormatError(
                fmt::format("{}: index {} outside [0, {})", where, idx[i + k], piece.positions.size()));
        piece.triangles.emplace_back(static_cast<int>(idx[i]), static_cast<int>(idx[i + 1]),
                                     static_cast<int>(idx[i + 2]));
        piece.parts.push_back(*part);
      }
      if (piece.normals.empty()) piece.compute_normals();
      mesh.append(piece);
    }
  }
  return checked(std::move(mesh), path);
}

void write_mesh(const Mesh& mesh, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return write_obj(mesh, path);
  if (ext == ".ply") return write_ply(mesh, path);
  if (ext == ".glb") return write_glb(mesh, path);
  throw Error(
      fmt::format("cannot write '{}': unknown mesh extension '{}' (use .obj, .ply or .glb)", path, ext));
}

Mesh read_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".glb") return read_glb(path);
  throw Error(
      fmt::format("cannot read '{}': unknown mesh extension '{}' (use .obj, .ply or .glb)", path, ext));
}

}  // namespace procspace
