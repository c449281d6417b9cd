// Running the built `procspace` binary from CLI tests: exit code and output, files, PNG sizes, and a
// fixture with a scratch folder per test process that skips when the binary is not built.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace procspace::test {

namespace fs = std::filesystem;

inline std::string procspace_binary() {
  return std::string(PROCSPACE_BINARY_DIR) + "/bin/procspace";
}

struct RunResult {
  int code = -1;
  std::string output;  // stdout and stderr
};

// Runs `procspace ARGS` through the shell; code is -1 when it did not exit normally.
inline RunResult run_procspace(const std::string& args) {
  RunResult r;
  FILE* pipe = ::popen((procspace_binary() + " " + args + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct SplitResult {
  int code = -1;
  std::string out, err;  // stdout, stderr
};

// Runs `BINARY ARGS` through the shell with stdout and stderr apart; code is -1 when it did not exit
// normally.
inline SplitResult run_split(const std::string& binary, const std::string& args) {
  static int counter = 0;
  const fs::path err_file = fs::temp_directory_path() / ("procspace_stderr_" + std::to_string(::getpid()) +
                                                         "_" + std::to_string(counter++));
  SplitResult r;
  FILE* pipe = ::popen((binary + " " + args + " 2>" + err_file.string()).c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  std::error_code ec;
  fs::remove(err_file, ec);
  return r;
}

inline SplitResult run_procspace_split(const std::string& args) {
  return run_split(procspace_binary(), args);
}

// Exactly one line: the promise for every refusal (docs/RELIABILITY.md).
inline bool is_one_line(const std::string& text) {
  return !text.empty() && text.back() == '\n' && text.find('\n') == text.size() - 1;
}

// Every file under `path` (or the file itself) with its bytes, to show that a refused command left an input
// as it was.
inline std::map<std::string, std::string> snapshot(const fs::path& path) {
  std::map<std::string, std::string> files;
  if (fs::is_regular_file(path)) files[""] = slurp(path);
  if (fs::is_directory(path))
    for (const auto& e : fs::recursive_directory_iterator(path))
      files[fs::relative(e.path(), path).string()] = e.is_regular_file() ? slurp(e.path()) : "<folder>";
  return files;
}

// Width and height from a PNG's IHDR chunk (big-endian at bytes 16 and 20); {0, 0} if it is no PNG.
inline std::pair<int, int> png_size(const fs::path& path) {
  const std::string s = slurp(path);
  if (s.size() < 24 || s.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0) return {0, 0};
  const auto be32 = [&](size_t at) {
    return int(uint8_t(s[at])) << 24 | int(uint8_t(s[at + 1])) << 16 | int(uint8_t(s[at + 2])) << 8 |
           int(uint8_t(s[at + 3]));
  };
  return {be32(16), be32(20)};
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(procspace_binary()))
      GTEST_SKIP() << "procspace binary not built in " << PROCSPACE_BINARY_DIR;
    dir_ = fs::temp_directory_path() / ("procspace_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return path(name);
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // `args` (DIR/ is the scratch folder) exits 2 with one line on stderr holding each of `says`, and leaves
  // the scratch folder, inputs included, as it was.
  void expect_refused(const std::string& args_with_dir, const std::vector<std::string>& says) const {
    std::string args = args_with_dir;
    for (size_t at; (at = args.find("DIR/")) != std::string::npos;) args.replace(at, 4, path("") + "/");
    const auto before = snapshot(dir_);
    const SplitResult r = run_procspace_split(args);
    EXPECT_EQ(r.code, 2) << args_with_dir << "\n" << r.err << r.out;
    EXPECT_TRUE(is_one_line(r.err)) << args_with_dir << ": stderr is not one line:\n" << r.err;
    for (const std::string& s : says)
      EXPECT_NE(r.err.find(s), std::string::npos) << args_with_dir << ": " << r.err;
    EXPECT_EQ(snapshot(dir_), before) << args_with_dir << " changed the scratch folder";
  }
  fs::path dir_;
};

}  // namespace procspace::test
