#include "procspace/models/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>

#include "mesh_io_detail.hpp"
#include "procspace/models/error.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace mesh_io {

std::optional<Part> part_from_name(std::string_view name) {
  for (int i = 0; i < kPartCount; ++i)
    if (name == material(static_cast<Part>(i)).name) return static_cast<Part>(i);
  return std::nullopt;
}

Mesh checked(Mesh mesh, const std::string& path) {
  try {
    mesh.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("'{}': {}", path, e.what()));
  }
  return mesh;
}

std::optional<Eigen::Vector3f> unit_normal(const Eigen::Vector3f& n) {
  const float len = n.norm();
  if (!std::isfinite(len) || len < 1e-12f) return std::nullopt;
  if (std::abs(len - 1.0f) <= 1e-6f) return n;
  return Eigen::Vector3f(n / len);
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

long parse_long(std::string_view token, const std::string& where) {
  long value = 0;
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc() || ptr != token.data() + token.size())
    throw FormatError(fmt::format("{}: '{}' is not an integer", where, token));
  return value;
}

}  // namespace mesh_io

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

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
