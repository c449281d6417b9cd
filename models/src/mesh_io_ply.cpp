// Binary little-endian PLY: vertex x y z (nx ny nz), face vertex_indices and a part id.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <optional>
#include <string_view>

#include "little_endian.hpp"
#include "mesh_io_detail.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/mesh_io.hpp"

namespace procspace {
namespace {

using namespace mesh_io;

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

}  // namespace procspace
