// check_outputs(): outputs that are, or lie inside, inputs; folders replacing files; unwritable folders.
#include "procspace/models/output_check.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

namespace fs = std::filesystem;

class OutputCheck : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("procspace_output_check_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in");
    std::ofstream(dir_ / "in" / "manifest.json") << "{}";
    std::ofstream(dir_ / "file.txt") << "x";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  // The message of the refusal, or "" when accepted.
  std::string refusal(const std::vector<OutputPath>& outputs) const {
    try {
      check_outputs({{"in", p("in")}, {"--params", p("file.txt")}}, outputs);
      return "";
    } catch (const Error& e) {
      return e.what();
    }
  }
  fs::path dir_;
};

TEST_F(OutputCheck, RefusesOutputsThatDestroyInputs) {
  EXPECT_NE(refusal({{"--out", p("in"), OutputKind::kFolder}}).find("is the input in"), std::string::npos);
  EXPECT_NE(refusal({{"--out", p("in/manifest.json")}}).find("inside the input folder"), std::string::npos);
  EXPECT_NE(refusal({{"--out", p("file.txt")}}).find("is the input --params"), std::string::npos);
  EXPECT_NE(refusal({{"--out", p("in/../file.txt")}}).find("is the input"), std::string::npos);
  EXPECT_NE(refusal({{"--out", p(""), OutputKind::kFolder}}).find("would replace the folder holding"),
            std::string::npos);
}

TEST_F(OutputCheck, RefusesFoldersOverFilesAndFilesOverFolders) {
  std::ofstream(dir_ / "other.txt") << "y";
  EXPECT_NE(refusal({{"--out", p("other.txt"), OutputKind::kFolder}}).find("would replace an existing file"),
            std::string::npos);
  EXPECT_NE(refusal({{"--out", p("other.txt"), OutputKind::kFolderInto}}).find("existing file"),
            std::string::npos);
  fs::create_directories(dir_ / "folder");
  EXPECT_NE(refusal({{"--png", p("folder")}}).find("is a folder"), std::string::npos);
  EXPECT_NE(refusal({{"--png", p("a.jpg"), OutputKind::kFile, {".png"}}}).find("'.jpg'"), std::string::npos);
  EXPECT_NE(refusal({{"--png", p("missing/a.png")}}).find("does not exist"), std::string::npos);
  EXPECT_NE(refusal({{"--a", p("x.png")}, {"--b", p("x.png")}}).find("name the same file"),
            std::string::npos);
}

TEST_F(OutputCheck, AcceptsNewAndEarlierOutputs) {
  EXPECT_EQ(refusal({{"--out", p("new/deeper"), OutputKind::kFolder}}), "");
  EXPECT_EQ(refusal({{"--out", p("x.png"), OutputKind::kFile, {".png"}}}), "");
  EXPECT_EQ(refusal({{"--out", p("in2"), OutputKind::kFolderInto}}), "");
  EXPECT_EQ(refusal({{"--out", ""}}), "");     // an option not given
  EXPECT_EQ(fs::exists(dir_ / "new"), false);  // checking writes nothing
  EXPECT_EQ(obj_material_path("a/b.obj"), "a/b.mtl");
  EXPECT_EQ(obj_material_path("a/b.ply"), "a/b.ply");
}

}  // namespace
}  // namespace procspace
