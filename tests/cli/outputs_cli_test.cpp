// No output may destroy an input, and a refused or failed command leaves no file: exit code 2, one line
// naming the option and path, the input byte-identical afterwards (docs/RELIABILITY.md).
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

class OutputsCli : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (IsSkipped()) return;
    // A copy of the shipped bundle (never the repository's own), a dataset-like folder and loose files.
    fs::copy(fs::path(PROCSPACE_SOURCE_DIR) / "data/bundles/containers", dir_ / "bundle",
             fs::copy_options::recursive);
    fs::create_directories(dir_ / "ds");
    write("ds/manifest.json", "{\"format\": \"procspace-dataset\"}\n");
    write("ds/params.npy", "not really npy");
    write("params.csv", "height\n0.5\n");
    write("landmarks.csv", "0.1,0.2\n0.3,0.4\n");
    write("query.csv", "0.1,0.2\n");
    write("study.sqlite", "not really SQLite, but nobody may overwrite it");
    write("file.txt", "a user's file");
    fs::create_directories(dir_ / "folder");
  }
};

TEST_F(OutputsCli, AnOutputThatIsAnInputIsRefused) {
  expect_refused("train DIR/ds --out DIR/ds", {"--out", "is the input", "dataset"});
  expect_refused("decode DIR/bundle --latent 0,0,0 --out DIR/bundle/manifest.json",
                 {"--out", "inside the input folder", "bundle"});
  expect_refused("grid DIR/bundle --out DIR/bundle/weights.bin", {"--out", "inside the input folder"});
  expect_refused("study export DIR/study.sqlite --out DIR/study.sqlite", {"--out", "is the input"});
  expect_refused("features containers --params-csv DIR/params.csv --out DIR/params.csv",
                 {"--out", "--params-csv"});
  expect_refused("kde logpdf --landmarks DIR/landmarks.csv --query DIR/query.csv --out DIR/landmarks.csv",
                 {"--out", "--landmarks"});
  expect_refused("eval DIR/bundle --baseline DIR/bundle --json DIR/bundle/manifest.json", {"--json"});
  expect_refused("study report DIR/study.sqlite --out DIR/study.sqlite", {"--out"});
}

TEST_F(OutputsCli, PathsAreComparedCanonically) {
  fs::create_symlink(dir_ / "ds", dir_ / "link");
  expect_refused("train DIR/link --out DIR/ds", {"--out", "is the input"});
  expect_refused("train DIR/ds --out DIR/folder/../ds/", {"--out", "is the input"});
  expect_refused("train DIR/ds/ --out DIR/ds/sub", {"--out", "inside the input folder"});
  // An output folder replaced as a whole must not hold an input either.
  expect_refused("train DIR/ds --out DIR/", {"--out"});
}

TEST_F(OutputsCli, AFolderOutputNeverReplacesAFile) {
  expect_refused("train DIR/ds --out DIR/file.txt", {"--out", "would replace an existing file"});
  expect_refused("sample containers --target 8 --out DIR/file.txt",
                 {"--out", "would replace an existing file"});
  expect_refused("pipeline containers --out DIR/file.txt", {"--out", "would replace an existing file"});
  // Nor a folder of someone else's files.
  write("folder/notes.txt", "keep me");
  expect_refused("sample containers --target 8 --out DIR/folder", {"--out", "manifest.json"});
}

TEST_F(OutputsCli, AFileOutputIsCheckedBeforeAnyWork) {
  expect_refused("generate containers --out DIR/a.json --png DIR/folder", {"--png", "is a folder"});
  expect_refused("generate containers --out DIR/a.obj --png /proc/x.png", {"--png", "/proc"});
  expect_refused("generate containers --out DIR/missing/a.obj", {"--out", "does not exist"});
  expect_refused("generate containers --out DIR/a.stl", {"--out", ".stl"});
  expect_refused("generate containers --out DIR/a.png --png DIR/a.png", {"--out"});
  expect_refused("grid DIR/bundle --out DIR/g.jpg", {"--out", ".jpg"});
  expect_refused("qmc --quartets DIR/file.txt --out DIR/file.txt", {"--out", "is the input"});
}

TEST_F(OutputsCli, AFolderTheFileSystemRefusesIsOneLineExitTwo) {
  const std::string too_long = "DIR/" + std::string(300, 'a') + "/run";  // a name over NAME_MAX
  expect_refused("pipeline containers --out " + too_long, {"--out", "cannot create the folder"});
}

TEST_F(OutputsCli, ASimulationWithADamagedBundleLeavesNoDatabase) {
  { std::ofstream(dir_ / "bundle/weights.bin", std::ios::binary | std::ios::trunc) << "short"; }
  expect_refused("study simulate --model DIR/bundle --participants 1 --out DIR/new.sqlite", {"bundle"});
  EXPECT_FALSE(fs::exists(dir_ / "new.sqlite"));
}

TEST_F(OutputsCli, WhatIsAllowedStillWorks) {
  // A file output replaced by a new version, and an output beside (not inside) an input.
  const SplitResult json = run_procspace_split("generate containers --out " + path("file.json"));
  ASSERT_EQ(json.code, 0) << json.err;
  const SplitResult again = run_procspace_split("generate containers --random 3 --out " + path("file.json"));
  EXPECT_EQ(again.code, 0) << again.err;
  const SplitResult decoded =
      run_procspace_split("decode " + path("bundle") + " --latent 0,0,0 --out " + path("bundle.json"));
  EXPECT_EQ(decoded.code, 0) << decoded.err;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "bundle.json"));
}

}  // namespace
