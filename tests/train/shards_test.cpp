#include "procspace/train/shards.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;

class ShardFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("procspace_shards_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir() const { return dir_.string(); }
  fs::path dir_;
};

TrainOptions tiny_options() {
  TrainOptions o;
  o.pretrain_epochs = 2;
  o.finetune_epochs = 4;
  o.batch_size = 16;
  o.learning_rate = 3e-3;
  o.seed = 7;
  return o;
}

using Shards = ShardFolder;

TEST_F(Shards, FileKeepsItsErrorsExactlyForItsKeyOnly) {
  const ReconstructionErrors e{0.1 + 0.2, 1.0 / 3.0, std::sqrt(2.0)};
  const std::string path = (dir_ / "s.json").string();
  write_shard(path, "key one", e);
  const auto back = read_shard(path, "key one");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->param_mse, e.param_mse);  // exactly: the merge must equal an unsharded run
  EXPECT_EQ(back->feature_mse, e.feature_mse);
  EXPECT_EQ(back->e_total, e.e_total);
  EXPECT_FALSE(read_shard(path, "key two").has_value());
  EXPECT_FALSE(read_shard((dir_ / "none.json").string(), "key one").has_value());
  { std::ofstream(path) << "{\"format\": \"procspace-shard\", \"version\": 1, \"key\": \"key one\""; }
  EXPECT_FALSE(read_shard(path, "key one").has_value());  // damaged: computed again
  fs::create_directories(dir_ / "folder.json");
  EXPECT_FALSE(read_shard((dir_ / "folder.json").string(), "key one").has_value());
  EXPECT_THROW(write_shard((dir_ / "folder.json").string(), "key one", e), Error);
}

TEST_F(Shards, KeysChangeWithWhatChangesTheResultOnly) {
  const TrainingData data = make_synthetic_data(20, 4, 6, 2);
  const TrainOptions o = tiny_options();
  const CvShard shard{DenoiseMode::kParams, 1};
  const std::string key = cv_shard_key(data, o, 4, shard);
  TrainOptions faster = o;
  faster.threads = 2, faster.parallel_trainings = 2;
  EXPECT_EQ(cv_shard_key(data, faster, 4, shard), key);
  TrainOptions other = o;
  other.seed = 8;
  EXPECT_NE(cv_shard_key(data, other, 4, shard), key);
  other = o;
  other.code_noise = 0.1;
  EXPECT_NE(cv_shard_key(data, other, 4, shard), key);
  EXPECT_NE(cv_shard_key(data, o, 5, shard), key);
  EXPECT_NE(cv_shard_key(data, o, 4, {DenoiseMode::kBoth, 1}), key);
  TrainingData changed = data;
  changed.features(3, 2) += 1e-3f;
  EXPECT_NE(cv_shard_key(changed, o, 4, shard), key);
  EXPECT_NE(c_shard_key(data, o, {}, 2.0), c_shard_key(data, o, {}, 2.0 * (1 + 1e-15)));

  // File names: folds from 1; a candidate's c exactly, so a task given the name's number computes it.
  EXPECT_EQ(fs::path(cv_shard_path(dir(), 4, shard)).filename(), "cv-2-of-4-params.json");
  EXPECT_EQ(fs::path(c_shard_path(dir(), std::sqrt(2.0))).filename(), "c-1.4142135623730951.json");
  EXPECT_EQ(cv_shards(3).size(), 12u);
}

TEST_F(Shards, MergeNamesTheMissingShards) {
  const TrainingData data = make_synthetic_data(20, 4, 6, 2);
  const TrainOptions o = tiny_options();
  for (const CvShard& s : cv_shards(2))
    if (!(s.mode == DenoiseMode::kNone && s.fold == 1))
      write_shard(cv_shard_path(dir(), 2, s), cv_shard_key(data, o, 2, s), {1, 1, 1});
  try {
    merge_cv_shards(dir(), data, o, 2);
    FAIL() << "merged without a shard";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("1 of 8 shards"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cv-2-of-2-none.json"), std::string::npos) << e.what();
  }
  write_shard(cv_shard_path(dir(), 2, {DenoiseMode::kNone, 1}), "another key", {1, 1, 1});
  EXPECT_THROW(merge_cv_shards(dir(), data, o, 2), Error);
}

using ShardedTraining = ShardFolder;

// cv as 4 x folds shards and the c search through a batch trainer of shards give exactly the unsharded
// results, however wide the batches; a second run computes nothing.
TEST_F(ShardedTraining, EqualsTheUnshardedRun) {
  const TrainingData data = make_synthetic_data(30, 4, 6, 2);
  const TrainOptions o = tiny_options();
  const CrossValidationResult whole = cross_validate(data, o, 3);
  for (const CvShard& s : cv_shards(3)) run_cv_shard(dir(), data, o, 3, s);
  EXPECT_EQ(merge_cv_shards(dir(), data, o, 3).to_json(), whole.to_json());

  CSearchOptions search;
  search.max_steps = 4;
  const CSearchResult serial = search_c(data, o, search);
  int trained = 0;
  search.lookahead = 3;
  search.train_batch = [&](const std::vector<double>& cs) {
    std::vector<ReconstructionErrors> errors;
    for (double c : cs) {
      trained += !read_shard(c_shard_path(dir(), c), c_shard_key(data, o, search, c)).has_value();
      errors.push_back(run_c_shard(dir(), data, o, search, c));
    }
    return errors;
  };
  const CSearchResult sharded = search_c(data, o, search);
  EXPECT_EQ(sharded.best_c, serial.best_c);
  ASSERT_EQ(sharded.steps.size(), serial.steps.size());
  for (size_t i = 0; i < serial.steps.size(); ++i) {
    EXPECT_EQ(sharded.steps[i].c, serial.steps[i].c);
    EXPECT_EQ(sharded.steps[i].objective, serial.steps[i].objective);
  }
  EXPECT_GT(trained, static_cast<int>(serial.steps.size()));  // candidates trained ahead, not taken
  const int first = trained;
  search_c(data, o, search);
  EXPECT_EQ(trained, first);
}

}  // namespace
}  // namespace procspace::train
