// Shared by the fuzz targets: a per-process scratch folder, files from the input bytes, and the one exception
// a loader may throw on bad input (procspace::Error; anything else escapes and libFuzzer reports it).
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "procspace/models/error.hpp"

namespace procspace::fuzz {

// Separates the files of a multi-file input (dataset, bundle): manifest, then the next file, ...
inline constexpr std::string_view kFileSeparator = "\n--8<-- procspace fuzz next file --8<--\n";

// A folder of this process, emptied at each call's start by reset_scratch(); removed at exit.
inline const std::filesystem::path& scratch_root() {
  static const std::filesystem::path root = [] {
    const std::filesystem::path p =
        std::filesystem::temp_directory_path() / ("procspace-fuzz-" + std::to_string(getpid()));
    std::filesystem::create_directories(p);
    std::atexit([] { std::filesystem::remove_all(scratch_root()); });
    return p;
  }();
  return root;
}

// An empty scratch sub-folder `name` (a fresh one each call, so no input sees the last one's files).
inline std::string reset_scratch(const std::string& name) {
  const std::filesystem::path p = scratch_root() / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

inline void write_bytes(const std::string& path, std::string_view bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// The input cut at kFileSeparator: at most `count` parts (the last keeps any further separators).
inline std::vector<std::string_view> split_files(const uint8_t* data, size_t size, size_t count) {
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  while (parts.size() + 1 < count) {
    const size_t at = rest.find(kFileSeparator);
    if (at == std::string_view::npos) break;
    parts.push_back(rest.substr(0, at));
    rest.remove_prefix(at + kFileSeparator.size());
  }
  parts.push_back(rest);
  return parts;
}

inline std::string as_string(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs `load`; a procspace::Error is the promised answer to bad input, anything else is a finding.
template <class Fn>
void expect_only_procspace_errors(Fn&& load) {
  try {
    load();
  } catch (const procspace::Error&) {
  }
}

}  // namespace procspace::fuzz
