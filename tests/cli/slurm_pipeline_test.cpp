// `procspace pipeline --executor slurm` on a real single-node Slurm cluster (scripts/local-slurm, started by
// the ctest fixture in tests/CMakeLists.txt, which sets SLURM_CONF): a failed array task is reported with its
// log, the rerun computes only that shard, and every output (the dataset from pool feature shards, the
// bundle from c candidate shards, cv.json) equals the local executor's.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

// As train_cli_test's tiny pipeline, with 2 trainings at once (the local executor runs shards side by side).
const std::string kTinyPipeline =
    "pipeline containers --target 12 --max-iter 2 --threads 2 --epochs 4 --search-epochs 2 --folds 2 "
    "--cv-epochs 2 --densities 2 --latent-grid 2 --yardstick 4 --grid-count 2 --tile 32";

// A pipeline on Slurm, stopped after 4 minutes (then its "waiting for Slurm job" lines say what it waited
// for, and the cluster's log tails are in the fixture's SlurmCluster.Stop output).
RunResult run_on_slurm(const std::string& args) {
  const SplitResult r = run_split("timeout 240 " + procspace_binary(), args + " --executor slurm");
  return {r.code, r.out + r.err};
}

class SlurmPipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(procspace_binary()))
      GTEST_SKIP() << "procspace binary not built in " << PROCSPACE_BINARY_DIR;
    if (!std::getenv("SLURM_CONF"))
      GTEST_SKIP() << "no Slurm cluster: run through ctest, whose fixture starts scripts/local-slurm";
    dir_ = fs::temp_directory_path() / ("procspace_slurm_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

TEST_F(SlurmPipeline, FailedShardIsReportedRerunResumesAndOutputsEqualLocal) {
  const fs::path local = dir_ / "local", slurm = dir_ / "slurm";
  const RunResult l = run_procspace(kTinyPipeline + " --out " + local.string());
  ASSERT_EQ(l.code, 0) << l.output;

  // A folder where one cv shard's file goes: that array task fails to write it.
  const fs::path blocked = slurm / "shards" / "cv" / "cv-2-of-2-params.json";
  fs::create_directories(blocked);
  const RunResult failed = run_on_slurm(kTinyPipeline + " --max-jobs 2 --out " + slurm.string());
  EXPECT_EQ(failed.code, 2) << failed.output;
  EXPECT_NE(failed.output.find("pool: 1 shard as Slurm job array"), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("c-search: 2 shards as Slurm job array"), std::string::npos) << failed.output;
  EXPECT_NE(failed.output.find("cv: 1 of 8 shards failed on Slurm: cv params fold 2/2 (log " +
                               (slurm / "slurm" / "cv-").string()),
            std::string::npos)
      << failed.output;
  EXPECT_FALSE(fs::exists(slurm / "cv.json"));

  fs::remove(blocked);
  const RunResult resumed = run_on_slurm(kTinyPipeline + " --out " + slurm.string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("[3/7] bundle: valid output kept"), std::string::npos) << resumed.output;
  EXPECT_NE(resumed.output.find("cv: 1 shard as Slurm job array"), std::string::npos) << resumed.output;

  // Every output the two runs share is byte-identical, up to the output folder's name (eval.json names the
  // bundles) and cairo's surface numbers in SVGs (a count of the surfaces the process drew, fewer in the
  // resumed run); pipeline.json and report.html hold timings.
  const auto normalized = [](std::string text, const fs::path& out) {
    for (size_t at = 0; (at = text.find(out.string(), at)) != std::string::npos;)
      text.replace(at, out.string().size(), "OUT");
    return std::regex_replace(text, std::regex("surface[0-9]+"), "surface");
  };
  size_t compared = 0;
  for (const auto& entry : fs::recursive_directory_iterator(local)) {
    const fs::path rel = fs::relative(entry.path(), local);
    if (!entry.is_regular_file() || rel == "pipeline.json" || rel == "report.html") continue;
    ASSERT_TRUE(fs::is_regular_file(slurm / rel)) << rel;
    EXPECT_EQ(normalized(slurp(entry.path()), local), normalized(slurp(slurm / rel), slurm)) << rel;
    ++compared;
  }
  EXPECT_GE(compared, 20u);
  EXPECT_TRUE(fs::exists(slurm / "shards" / "cv" / "cv-2-of-2-params.json"));
}

}  // namespace
