// The shard commands any scheduler can run (docs/SCALING.md): `procspace cv --fold K --mode M --shards DIR`
// and `procspace train --c-candidate C --shards DIR`, merged by the same commands with --shards, equal the
// unsharded commands byte for byte.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

class ShardsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(procspace_binary())) return;
    dir_ = fs::temp_directory_path() / ("procspace_shards_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    sampled_ = run_procspace("sample containers --target 12 --max-iter 1 --out " + dataset());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    if (!fs::exists(procspace_binary()))
      GTEST_SKIP() << "procspace binary not built in " << PROCSPACE_BINARY_DIR;
    ASSERT_EQ(sampled_.code, 0) << sampled_.output;
  }
  static std::string dataset() { return (dir_ / "dataset").string(); }
  static std::string at(const std::string& name) { return (dir_ / name).string(); }
  static fs::path dir_;
  static RunResult sampled_;
};
fs::path ShardsCli::dir_;
RunResult ShardsCli::sampled_;

TEST_F(ShardsCli, CvFoldsAndModesMergeToTheWholeCv) {
  const std::string cv = "cv " + dataset() + " --folds 2 --epochs 2 --c 2";
  const RunResult whole = run_procspace(cv + " --json " + at("whole.json"));
  ASSERT_EQ(whole.code, 0) << whole.output;
  for (const char* mode : {"features", "params", "both", "none"})
    for (int fold = 1; fold <= 2; ++fold) {
      const RunResult r = run_procspace(cv + " --fold " + std::to_string(fold) + " --mode " + mode +
                                        " --shards " + at("cv-shards"));
      ASSERT_EQ(r.code, 0) << r.output;
      EXPECT_NE(r.output.find("cv-" + std::to_string(fold) + "-of-2-" + mode + ".json"), std::string::npos)
          << r.output;
    }
  const RunResult merged =
      run_procspace(cv + " --shards " + at("cv-shards") + " --json " + at("merged.json"));
  ASSERT_EQ(merged.code, 0) << merged.output;
  EXPECT_EQ(merged.output.find("fold 1/2: e_total"), std::string::npos) << "a kept shard ran again";
  EXPECT_EQ(slurp(at("merged.json")), slurp(at("whole.json")));

  // Other options: every shard is computed again, in this process.
  const RunResult other =
      run_procspace(cv + " --seed 2 --shards " + at("cv-shards") + " --json " + at("other.json"));
  ASSERT_EQ(other.code, 0) << other.output;
  EXPECT_NE(other.output.find("cv none fold 2/2: e_total"), std::string::npos) << other.output;
  EXPECT_NE(slurp(at("other.json")), slurp(at("whole.json")));
}

TEST_F(ShardsCli, CSearchCandidatesAreKeptByTheSearch) {
  const std::string train = "train " + dataset() + " --epochs 2 --search-epochs 2";
  const RunResult one = run_procspace(train + " --c-candidate 1 --shards " + at("c-shards"));
  ASSERT_EQ(one.code, 0) << one.output;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "c-shards" / "c-1.json"));
  const RunResult sharded =
      run_procspace(train + " --shards " + at("c-shards") + " --out " + at("b-sharded"));
  ASSERT_EQ(sharded.code, 0) << sharded.output;
  const RunResult plain = run_procspace(train + " --out " + at("b-plain"));
  ASSERT_EQ(plain.code, 0) << plain.output;
  for (const char* name : {"manifest.json", "weights.bin"})
    EXPECT_EQ(slurp(dir_ / "b-sharded" / name), slurp(dir_ / "b-plain" / name)) << name;
}

TEST_F(ShardsCli, PoolFeatureShardsGiveTheSameDataset) {
  const std::string sample = "sample containers --target 12 --max-iter 2";
  for (const char* part : {"1/3", "2/3", "3/3"}) {
    const RunResult r = run_procspace(sample + " --pool-shard " + part + " --shards " + at("pool-shards"));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  EXPECT_TRUE(fs::is_regular_file(dir_ / "pool-shards" / "pool-3-of-3.json"));
  const RunResult sharded =
      run_procspace(sample + " --shards " + at("pool-shards") + " --out " + at("ds-sharded"));
  ASSERT_EQ(sharded.code, 0) << sharded.output;
  // The first iteration's 24 draws came from the shards: only the second iteration's 6 were extracted.
  EXPECT_NE(sharded.output.find("features 6/6"), std::string::npos) << sharded.output;
  EXPECT_EQ(sharded.output.find("features 24/24"), std::string::npos) << sharded.output;
  const RunResult plain = run_procspace(sample + " --out " + at("ds-plain"));
  ASSERT_EQ(plain.code, 0) << plain.output;
  for (const char* name : {"manifest.json", "params.npy", "features.npy"})
    EXPECT_EQ(slurp(dir_ / "ds-sharded" / name), slurp(dir_ / "ds-plain" / name)) << name;
  // Shards of another seed are not used.
  const RunResult other =
      run_procspace(sample + " --seed 2 --shards " + at("pool-shards") + " --out " + at("ds-2"));
  ASSERT_EQ(other.code, 0) << other.output;
  EXPECT_NE(other.output.find("features 24/24"), std::string::npos) << other.output;
}

TEST_F(ShardsCli, ShardOptionsAreCheckedBeforeAnyWork) {
  const std::string cv = "cv " + dataset() + " --folds 2 --epochs 2";
  for (const auto& [args, message] : std::vector<std::pair<std::string, std::string>>{
           {cv + " --fold 3 --mode params --shards " + at("x"), "--fold 3 is above --folds 2"},
           {cv + " --fold 1 --shards " + at("x"), "--fold needs --mode"},
           {cv + " --shards " + at("x"), "--json is required"},
           {cv + " --fold 1 --mode sideways --shards " + at("x"), "--mode"},
           {"train " + dataset() + " --c-candidate 2", "--c-candidate needs --shards"},
           {"train " + dataset() + " --c-candidate 0 --shards " + at("x"), "--c-candidate"},
           {"train " + dataset(), "--out is required"},
           {"pipeline containers --max-jobs 2 --out " + at("x"),
            "--max-jobs are options of --executor slurm"},
           {"pipeline containers --executor pbs --out " + at("x"), "--executor"},
           {"sample containers --target 12 --pool-shard 3/2 --shards " + at("x"), "is not K/M"},
           {"sample containers --target 12 --pool-shard 1/2", "--pool-shard needs --shards"},
           {"sample containers --target 12", "--out is required"}}) {
    const RunResult r = run_procspace(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir_ / "x"));
}

}  // namespace
