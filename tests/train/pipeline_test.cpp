// The resumable stage runner of `procspace pipeline`, with stages that only count their runs: which stages
// run, which are kept, and what the state file records.
#include "procspace/train/pipeline.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <stdexcept>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;

// Three stages a -> b -> c (c also reads a); each run counts, each valid() throws while `broken` names it.
class Pipeline : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("procspace_pipeline_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<PipelineStage> stages() {
    std::vector<PipelineStage> out;
    for (const auto& [name, inputs] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"a", {}}, {"b", {"a"}}, {"c", {"a", "b"}}})
      out.push_back({name, keys_[name], inputs,
                     [this, name = name] {
                       if (broken_ == name) throw std::runtime_error(name + " output is damaged");
                     },
                     [this, name = name] { return name + " summary " + std::to_string(++runs_[name]); }});
    return out;
  }
  std::vector<StageReport> run() {
    lines_.clear();
    return run_pipeline(stages(), state(),
                        {[this](const std::string& l) { lines_.push_back(l); },
                         [this](const std::string& w) { warnings_.push_back(w); }});
  }
  std::string state() const { return (dir_ / "pipeline.json").string(); }

  fs::path dir_;
  std::map<std::string, std::string> keys_{{"a", "n=1"}, {"b", "epochs=2"}, {"c", "folds=3"}};
  std::map<std::string, int> runs_;
  std::string broken_;
  std::vector<std::string> lines_, warnings_;
};

TEST_F(Pipeline, FirstRunRunsEveryStageAndASecondKeepsThem) {
  const std::vector<StageReport> first = run();
  ASSERT_EQ(first.size(), 3u);
  for (const StageReport& r : first) EXPECT_TRUE(r.ran) << r.name;
  EXPECT_EQ(lines_.front(), "[1/3] a: running (not done yet)");
  EXPECT_EQ(first[2].summary, "c summary 1");
  const std::vector<StageReport> second = run();
  for (const StageReport& r : second) EXPECT_FALSE(r.ran) << r.name;
  EXPECT_EQ(second[1].summary, "b summary 1");  // as recorded
  EXPECT_EQ(lines_[1], "[2/3] b: valid output kept (b summary 1)");
  EXPECT_EQ(runs_, (std::map<std::string, int>{{"a", 1}, {"b", 1}, {"c", 1}}));
  // The state file records each stage's key with those of the stages it reads.
  const std::string text = read_file(state());
  EXPECT_NE(text.find("\"key\": \"folds=3; a: n=1; b: epochs=2; a: n=1\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"format\": \"procspace-pipeline\""), std::string::npos) << text;
}

TEST_F(Pipeline, ChangedOptionsRerunTheStageAndWhatReadsIt) {
  run();
  keys_["b"] = "epochs=5";
  const std::vector<StageReport> r = run();
  EXPECT_FALSE(r[0].ran);
  EXPECT_TRUE(r[1].ran);
  EXPECT_TRUE(r[2].ran);
  EXPECT_EQ(lines_[1], "[2/3] b: running (its options changed)");
  EXPECT_EQ(lines_[3].rfind("[3/3] c: running (its options changed); pipeline ETA ", 0), 0u)
      << lines_[3];  // its key holds b's
  EXPECT_EQ(runs_["a"], 1);
  EXPECT_EQ(runs_["c"], 2);
}

TEST_F(Pipeline, AnInvalidOutputRerunsItsStageAndWhatReadsIt) {
  run();
  broken_ = "b";
  const std::vector<StageReport> r = run();
  EXPECT_FALSE(r[0].ran);
  EXPECT_TRUE(r[1].ran);
  EXPECT_TRUE(r[2].ran);
  EXPECT_EQ(lines_[1], "[2/3] b: running (b output is damaged)");
  EXPECT_EQ(lines_[3].rfind("[3/3] c: running (stage b ran again); pipeline ETA ", 0), 0u) << lines_[3];
}

TEST_F(Pipeline, AFailedStageIsMissingFromTheStateAndRunsNextTime) {
  run();
  keys_["b"] = "epochs=9";
  std::vector<PipelineStage> s = stages();
  s[1].run = []() -> std::string { throw Error("training failed"); };
  EXPECT_THROW(run_pipeline(s, state()), Error);
  EXPECT_EQ(read_file(state()).find("\"b\""), std::string::npos);
  const std::vector<StageReport> r = run();
  EXPECT_FALSE(r[0].ran);
  EXPECT_TRUE(r[1].ran);
  EXPECT_EQ(lines_[1], "[2/3] b: running (not done yet)");
}

TEST_F(Pipeline, AnUnreadableStateFileIsIgnoredWithAWarning) {
  run();
  write_file_atomically(state(), "{not json");
  const std::vector<StageReport> r = run();
  ASSERT_EQ(warnings_.size(), 1u);
  EXPECT_NE(warnings_[0].find("ignoring unreadable"), std::string::npos) << warnings_[0];
  for (const StageReport& report : r) EXPECT_TRUE(report.ran) << report.name;
  write_file_atomically(state(), R"({"stages": {"a": 3}})");  // a stage record that is no object
  EXPECT_TRUE(run()[0].ran);
}

TEST_F(Pipeline, StageListsAreChecked) {
  std::vector<PipelineStage> s = stages();
  s[1].inputs = {"c"};  // a later stage
  EXPECT_THROW(run_pipeline(s, state()), Error);
  s = stages();
  s[2].name = "a";
  EXPECT_THROW(run_pipeline(s, state()), Error);
  EXPECT_FALSE(fs::exists(state()));  // refused before anything ran
}

TEST_F(Pipeline, StageLinesShowTheRunsEtaOnceAStageIsDone) {
  run();
  ASSERT_EQ(lines_.size(), 6u);
  EXPECT_EQ(lines_[0], "[1/3] a: running (not done yet)");  // nothing measured yet
  EXPECT_EQ(lines_[1].rfind("[1/3] a done in 00:00:00 (a summary 1); pipeline ETA ", 0), 0u) << lines_[1];
  EXPECT_EQ(lines_[2].rfind("[2/3] b: running (not done yet); pipeline ETA ", 0), 0u) << lines_[2];
  EXPECT_EQ(lines_[5], "[3/3] c done in 00:00:00 (c summary 1)");  // the last: no ETA
}

TEST_F(Pipeline, TheEtaCountsOnlyTheStagesThatRun) {
  run();
  keys_["c"] = "folds=4";
  PipelineEta eta;
  std::vector<std::string> lines;
  run_pipeline(stages(), state(), {[&](const std::string& l) { lines.push_back(l); }, {}, &eta});
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[2], "[3/3] c: running (its options changed)");  // a and b kept: no time measured
  EXPECT_EQ(lines[3], "[3/3] c done in 00:00:00 (c summary 2)");
}

// A clock the test sets, so the ETA's arithmetic is exact.
TEST(PipelineEta, RunningStageByItsOwnRateTheRestByTheRunsSecondsPerWeight) {
  double now = 0.0;
  PipelineEta eta([&now] { return now; });
  eta.plan({1.0, 3.0, 2.0});
  EXPECT_LT(eta.seconds_left(), 0.0);
  EXPECT_EQ(eta.text(), "");
  eta.start(0);
  now = 10.0;
  EXPECT_LT(eta.seconds_left(), 0.0);  // under way, no share done told yet
  eta.progress(0.5);                   // 10 s for half of weight 1: 20 s per weight
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 10.0 + 20.0 * 5.0);
  now = 16.0;
  eta.finish();  // weight 1 in 16 s
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 16.0 * 5.0);
  EXPECT_EQ(eta.text(), "pipeline ETA 00:01:20");
  eta.start(1);
  now = 22.0;  // no share told: the stage's weight at 16 s per weight, less its 6 s so far
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 16.0 * 3.0 - 6.0 + 16.0 * 2.0);
  eta.progress(0.25);  // 6 s for a quarter: 18 s left of it; 22 s for weight 1.75 before the last stage
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 18.0 + 22.0 / 1.75 * 2.0);
  eta.progress(7.0);  // clamped to done
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 22.0 / 4.0 * 2.0);
  eta.finish();
  eta.start(2);
  eta.finish();
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 0.0);
}

TEST(FormatDuration, RoundsToTheSecond) {
  EXPECT_EQ(format_duration(0.4), "00:00:00");
  EXPECT_EQ(format_duration(59.5), "00:01:00");
  EXPECT_EQ(format_duration(3 * 3600 + 61), "03:01:01");
}

}  // namespace
}  // namespace procspace::train
