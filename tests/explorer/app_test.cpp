// procspace-explorer's command line, run as the built binary: bad arguments, a screenshot over an input
// and unusable study files end with exit code 2 and one line on stderr, never an abort or a dialog that
// waits for nobody (docs/RELIABILITY.md, "Command line and explorer").
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "cli/cli_test_support.hpp"
#include "common/random_bundle.hpp"
#include "procspace/study/study.hpp"

namespace procspace::explorer {
namespace {

namespace fs = std::filesystem;
using procspace::test::is_one_line;
using procspace::test::run_split;
using procspace::test::snapshot;

const std::string kExe = std::string(PROCSPACE_BINARY_DIR) + "/bin/procspace-explorer";

class ExplorerApp : public ::testing::Test {
 protected:
  void SetUp() override {
    const char* display = std::getenv("DISPLAY");
    if (display == nullptr || *display == '\0') GTEST_SKIP() << "no X display (run under xvfb-run -a)";
    if (!fs::exists(kExe)) GTEST_SKIP() << kExe << " is not built";
    // One folder per test process: ctest -j runs the cases of this suite in parallel processes.
    dir_ = fs::path(PROCSPACE_BINARY_DIR) / "test_out" / ("explorer_app_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    bundle_ = procspace::testing::write_test_bundle((dir_ / "bundle").string());
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }

  // `timeout` turns a wait for a dialog nobody answers into exit code 124. XDG_RUNTIME_DIR is set as on a
  // desktop, else Qt warns about it on stderr.
  void expect_refused(const std::string& args, const std::vector<std::string>& says) {
    const fs::path runtime = fs::temp_directory_path() / ("procspace_xdg_" + std::to_string(::getpid()));
    fs::create_directories(runtime);
    fs::permissions(runtime, fs::perms::owner_all);
    const auto before = snapshot(dir_);
    const test::SplitResult r =
        run_split("XDG_RUNTIME_DIR=" + runtime.string() + " timeout 60 " + kExe, args + " --no-log");
    EXPECT_EQ(r.code, 2) << args << "\n" << r.err;
    EXPECT_TRUE(is_one_line(r.err)) << args << ": stderr is not one line:\n" << r.err;
    for (const std::string& s : says) EXPECT_NE(r.err.find(s), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(snapshot(dir_), before) << args << " changed its folder";
  }

  // The built-in study, changed by `edit`, then optionally one change to its JSON text.
  std::string study_file(const std::string& name, const std::function<void(study::Study&)>& edit,
                         const std::string& from = "", const std::string& to = "") {
    study::Study s = study::default_study("containers");
    edit(s);
    std::string json = study::to_json(s);
    if (!from.empty()) {
      const size_t at = json.find(from);
      EXPECT_NE(at, std::string::npos) << from;
      if (at != std::string::npos) json.replace(at, from.size(), to);
    }
    const fs::path p = dir_ / name;
    std::ofstream(p) << json;
    return p.string();
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
  std::string bundle_;
};

TEST_F(ExplorerApp, WindowSizesOutOfBoundsAreRefused) {
  for (const char* size : {"100000x100000", "0x0", "99999999999x1", "63x600", "1600x", "big"})
    expect_refused(bundle_ + " --screenshot " + path("s.png") + " --size " + size, {"--size", size});
}

TEST_F(ExplorerApp, AScreenshotNeverReplacesAnInput) {
  expect_refused(bundle_ + " --screenshot " + bundle_ + "/weights.bin", {"--screenshot", "weights.bin"});
  expect_refused(bundle_ + " --screenshot " + bundle_ + "/shot.png", {"--screenshot", "inside the input"});
  expect_refused(bundle_ + " --screenshot " + path("missing/s.png"), {"--screenshot", "does not exist"});
}

TEST_F(ExplorerApp, UnknownOptionsAreOneLine) {
  expect_refused(bundle_ + " --bogus", {"bogus"});
  expect_refused(bundle_ + " --tab nowhere", {"--tab", "nowhere"});
}

TEST_F(ExplorerApp, AMissingBundleWithAScreenshotIsOneLine) {
  expect_refused(path("no-bundle") + " --screenshot " + path("s.png"), {"no-bundle"});
}

TEST_F(ExplorerApp, UnusableStudyFilesExitTwoWithoutADialog) {
  const std::string full = study::to_json(study::default_study("containers"));
  {
    std::ofstream(dir_ / "empty.json");
    std::ofstream(dir_ / "garbage.json") << "\x01\x02 not json at all";
    std::ofstream(dir_ / "truncated.json") << full.substr(0, full.size() / 2);
  }
  const auto ours = [&](study::Study& s) { s.bundle = bundle_; };
  const std::string trees = std::string(PROCSPACE_SOURCE_DIR) + "/data/bundles/trees";
  const std::vector<std::pair<std::string, std::string>> cases{
      {path("empty.json"), "empty.json"},
      {path("garbage.json"), "garbage.json"},
      {path("truncated.json"), "truncated.json"},
      {study_file("version.json", [&](study::Study& s) { ours(s), s.version = 99; }), "version"},
      {study_file("model.json", [&](study::Study& s) { ours(s), s.model = "teapots"; }), "teapots"},
      {study_file("huge.json", ours, "\"scale\": 5", "\"scale\": 1e400"), "huge.json"},
      {study_file("nobundle.json", [&](study::Study& s) { s.bundle = path("no-bundle"); }), "no-bundle"},
      // A containers study pointed at the trees bundle.
      {study_file("trees.json", [&](study::Study& s) { s.bundle = trees; }), "trees"},
  };
  for (const auto& [file, says] : cases) expect_refused("--study " + file, {says});
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_NE(e.path().extension(), ".sqlite") << "a refused study left " << e.path();
}

}  // namespace
}  // namespace procspace::explorer
