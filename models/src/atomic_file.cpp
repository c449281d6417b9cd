#include "procspace/models/atomic_file.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "procspace/models/error.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

std::string temp_sibling(const std::string& path) {
  static std::atomic<int> counter{0};
  const fs::path p(path);
  return (p.parent_path() / fmt::format(".{}.tmp{}-{}", p.filename().string(), getpid(), counter++)).string();
}

}  // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = temp_sibling(path);
  try {
    write(tmp);
    fs::rename(tmp, path);
  } catch (const fs::filesystem_error& e) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw IoError(fmt::format("cannot write '{}': {}", path, e.code().message()));
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  write_atomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError(fmt::format("cannot open '{}' for writing", path));
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw IoError(fmt::format("cannot write '{}'", path));
  });
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("cannot open '{}'", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(fmt::format("cannot read '{}'", path));
  return ss.str();
}

void write_directory_atomically(const std::string& dir,
                                const std::function<void(const std::string&)>& write) {
  const std::string tmp = temp_sibling(dir);
  const std::string old = tmp + ".old";
  std::error_code ignored;
  try {
    fs::create_directories(tmp);
    write(tmp);
    if (fs::exists(dir)) fs::rename(dir, old);
    fs::rename(tmp, dir);
    fs::remove_all(old, ignored);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp, ignored);
    throw IoError(fmt::format("cannot write directory '{}': {}", dir, e.code().message()));
  } catch (...) {
    fs::remove_all(tmp, ignored);
    throw;
  }
}

}  // namespace procspace
