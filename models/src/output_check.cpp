#include "procspace/models/output_check.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "procspace/models/error.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

// The canonical form of a path that may not exist yet (its existing prefix resolved).
fs::path resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  if (ec) p = fs::absolute(path).lexically_normal();
  // "a/b/" and "a/b" are the same folder.
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p;
}

bool inside(const fs::path& child, const fs::path& folder) {
  const auto [f, c] = std::mismatch(folder.begin(), folder.end(), child.begin(), child.end());
  return f == folder.end() && c != child.end();
}

// Empty when a file can be created in `dir`, else the reason.
std::string write_probe(const fs::path& dir) {
  std::string name = (dir / ".procspace-write-test-XXXXXX").string();
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return std::strerror(errno);
  ::close(fd);
  ::unlink(name.c_str());
  return {};
}

std::string quoted(const OutputPath& o) {
  return fmt::format("{} '{}'", o.option, o.path);
}

void check_folder_writable(const OutputPath& o, fs::path dir) {
  std::error_code ec;
  while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.root_path()) dir = dir.parent_path();
  if (!fs::is_directory(dir, ec))
    throw IoError(fmt::format("{}: '{}' is not a folder", quoted(o), dir.string()));
  if (const std::string why = write_probe(dir); !why.empty())
    throw IoError(fmt::format("{}: cannot write in folder '{}' ({})", quoted(o), dir.string(), why));
}

void check_one(const OutputPath& o, const fs::path& p) {
  std::error_code ec;
  const fs::file_status status = fs::status(p, ec);
  const bool exists = fs::exists(status);
  if (o.kind == OutputKind::kFile) {
    if (exists && fs::is_directory(status))
      throw Error(fmt::format("{} is a folder; a file is expected", quoted(o)));
    if (exists && !fs::is_regular_file(status))
      throw Error(fmt::format("{} is not a regular file; it would be replaced", quoted(o)));
    if (!o.extensions.empty()) {
      const std::string ext = fs::path(o.path).extension().string();
      if (std::find(o.extensions.begin(), o.extensions.end(), ext) == o.extensions.end())
        throw Error(fmt::format("{}: unsupported extension '{}' (use {})", quoted(o), ext,
                                fmt::join(o.extensions, ", ")));
    }
    const fs::path parent = p.parent_path();
    if (!fs::is_directory(parent, ec))
      throw IoError(fmt::format("{}: folder '{}' does not exist", quoted(o), parent.string()));
    if (const std::string why = write_probe(parent); !why.empty())
      throw IoError(fmt::format("{}: cannot write in folder '{}' ({})", quoted(o), parent.string(), why));
    return;
  }
  if (exists && !fs::is_directory(status))
    throw Error(fmt::format("{}: the output folder would replace an existing file", quoted(o)));
  if (o.kind == OutputKind::kFolder && exists && !fs::is_empty(p, ec) && !fs::exists(p / "manifest.json", ec))
    throw Error(
        fmt::format("{} holds files but no manifest.json: it is not an earlier output and would be "
                    "replaced; choose a new or empty folder",
                    quoted(o)));
  check_folder_writable(o, exists ? p : p.parent_path());
}

}  // namespace

void check_outputs(const std::vector<PathUse>& inputs, const std::vector<OutputPath>& outputs) {
  std::vector<std::pair<const PathUse*, fs::path>> in;
  for (const PathUse& i : inputs) {
    std::error_code ec;
    if (i.path.empty() || !fs::exists(i.path, ec)) continue;  // its loader says it is missing
    in.emplace_back(&i, resolved(i.path));
  }
  std::vector<std::pair<const OutputPath*, fs::path>> done;
  for (const OutputPath& o : outputs) {
    if (o.path.empty()) continue;
    const fs::path p = resolved(o.path);
    for (const auto& [use, ip] : in) {
      std::error_code ec;
      const std::string what = fmt::format("{} '{}'", use->option, use->path);
      if (p == ip) throw Error(fmt::format("{} is the input {}; choose another output", quoted(o), what));
      if (inside(p, ip) && fs::is_directory(ip, ec))
        throw Error(fmt::format("{} is inside the input folder {}; choose another output", quoted(o), what));
      if (inside(ip, p) && o.kind != OutputKind::kFolderInto)
        throw Error(fmt::format("{} would replace the folder holding the input {}", quoted(o), what));
    }
    for (const auto& [other, op] : done)
      if (p == op) throw Error(fmt::format("{} and {} name the same file", quoted(o), other->option));
    check_one(o, p);
    done.emplace_back(&o, p);
  }
}

std::string obj_material_path(const std::string& obj_path) {
  fs::path p(obj_path);
  if (p.extension() != ".obj") return obj_path;
  return p.replace_extension(".mtl").string();
}

}  // namespace procspace
