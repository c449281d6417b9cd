// The resumable stage runner of `procspace pipeline`, with stages that only count their runs: which stages
// run, which are kept, and what the state file records.
#include "procspace/train/pipeline.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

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
  std::map<std::string, std::string> keys_{{"a", "n=1"},  {"b", "epochs=2"}, {"c", "folds=3"}, {"b1", "k=1"},
                                           {"b2", "k=2"}, {"b3", "k=3"},     {"b4", "k=4"}};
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
TEST(PipelineEta, TheWorkLeftAtTheRateTheRunHasDoneWorkSoFar) {
  double now = 0.0;
  PipelineEta eta([&now] { return now; });
  eta.plan({{"a", 1.0}, {"b", 3.0}, {"c", 2.0}});
  EXPECT_LT(eta.seconds_left(), 0.0);
  EXPECT_EQ(eta.text(), "");
  eta.start("a");
  now = 10.0;
  EXPECT_LT(eta.seconds_left(), 0.0);  // under way, no share done told yet
  eta.progress("a", 0.5);              // 10 s for weight 0.5: 20 s per weight, 5.5 left
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 20.0 * 5.5);
  now = 16.0;
  eta.finish("a");  // weight 1 in 16 s
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 16.0 * 5.0);
  EXPECT_EQ(eta.text(), "pipeline ETA 00:01:20");
  now = 20.0;  // nothing running: the 4 s between stages are not the run's work
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 16.0 * 5.0);
  // b and c at once: their shares together over the seconds the run has been busy.
  eta.start("b");
  eta.start("c");
  now = 24.0;
  eta.progress("b", 0.5);
  eta.progress("c", 0.25);                                 // 1 + 1.5 + 0.5 done in 20 s
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 20.0 / 3.0 * 3.0);  // 3 left
  eta.progress("c", 7.0);                                  // clamped to done
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 20.0 / 4.5 * 1.5);  // b's half left
  eta.progress("x", 0.5);                                  // no planned stage: ignored
  EXPECT_FALSE(eta.finished());
  eta.finish("b");
  eta.finish("c");
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 0.0);
  EXPECT_TRUE(eta.finished());
}

TEST(PipelineEta, NoLessThanARunningStageNeedsAtItsOwnRate) {
  double now = 0.0;
  PipelineEta eta([&now] { return now; });
  eta.plan({{"a", 10.0}, {"b", 1.0}});  // b's weight guessed too low for these options
  eta.start("a");
  now = 10.0;
  eta.finish("a");  // 1 s per weight
  eta.start("b");
  now = 20.0;
  eta.progress("b", 0.25);  // by the work: 20 s / 10.25 x 0.75 = 1.5 s; by b's own rate 30 s
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 30.0);
}

TEST(PipelineEta, AStageBesideOthersIsTimedByItsRateSinceItRunsAlone) {
  double now = 0.0;
  PipelineEta eta([&now] { return now; });
  eta.plan({{"a", 1.0}, {"b", 1.0}});
  eta.start("a");
  eta.start("b");
  now = 10.0;
  eta.progress("a", 0.1);  // slow while b takes most of the cores
  eta.progress("b", 0.9);
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 10.0 / 1.0 * 1.0);  // by the work alone: a's 90 s at its rate ignored
  now = 11.0;
  eta.finish("b");
  now = 21.0;
  eta.progress("a", 0.6);  // alone: 0.5 in 10 s, so 8 s more; by the work 21 s / 1.6 x 0.4 = 5.25 s
  EXPECT_DOUBLE_EQ(eta.seconds_left(), 8.0);
}

TEST(SlotPool, ServesRequestsInOrderAndNeverMoreThanItsSize) {
  SlotPool pool(2);
  pool.acquire(1);
  std::atomic<int> order{0};
  int two_at = -1, one_at = -1;
  // A request for both slots comes first, then one for one: the second waits behind the first even though
  // a slot is free.
  std::thread two([&] {
    pool.acquire(2);
    two_at = order++;
    pool.release(2);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // `two` is waiting
  std::thread one([&] {
    pool.acquire(1);
    one_at = order++;
    pool.release(1);
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(order.load(), 0);  // neither got its slots while one is held
  pool.release(1);
  two.join();
  one.join();
  EXPECT_EQ(two_at, 0);
  EXPECT_EQ(one_at, 1);
  EXPECT_EQ(pool.peak(), 2);
  pool.acquire(9);  // clamped to its size
  EXPECT_EQ(pool.peak(), 2);
  pool.release(9);
}

// Stages that read only `a` run at once on a pool of 2, never more than 2 of them, each as soon as its inputs
// are done; the state file records every stage that finished, also when one beside it fails.
class ConcurrentPipeline : public Pipeline {
 protected:
  // a, then b1..b4 (each reads a, holds one slot, and waits until another stage runs beside it or 2 s pass),
  // then c (reads b1 and b2).
  std::vector<PipelineStage> wide() {
    std::vector<PipelineStage> out;
    out.push_back({"a", "n=1", {}, {}, [this] { return count("a"); }});
    for (const char* name : {"b1", "b2", "b3", "b4"})
      out.push_back({name, keys_[name], {"a"}, {}, [this, name] { return overlap(name); }, 1.0, 1});
    out.push_back({"c", "c=1", {"b1", "b2"}, {}, [this] { return count("c"); }, 1.0, 1});
    return out;
  }
  std::string count(const std::string& name) {
    const std::lock_guard<std::mutex> lock(mutex_);
    return name + " " + std::to_string(++runs_[name]);
  }
  std::string overlap(const std::string& name) {
    std::unique_lock<std::mutex> lock(mutex_);
    ++runs_[name];
    max_at_once_ = std::max(max_at_once_, ++at_once_);
    const bool beside =
        changed_.wait_for(lock, std::chrono::seconds(2), [&] { return at_once_ > 1 || peers_; });
    peers_ = peers_ || at_once_ > 1;  // the first pair releases each other, and every stage after them
    changed_.notify_all();
    --at_once_;
    if (name == failing_) throw Error(name + " failed");
    return name + (beside ? " beside another" : " alone");
  }
  std::vector<StageReport> run_wide(SlotPool& pool) {
    lines_.clear();
    return run_pipeline(wide(), state(), {[this](const std::string& l) { lines_.push_back(l); }, {}}, &pool);
  }
  std::mutex mutex_;
  std::condition_variable changed_;
  int at_once_ = 0, max_at_once_ = 0;
  bool peers_ = false;
  std::string failing_;
};

TEST_F(ConcurrentPipeline, StagesWhoseInputsAreDoneRunAtOnceWithinTheSlots) {
  SlotPool pool(2);
  const std::vector<StageReport> r = run_wide(pool);
  ASSERT_EQ(r.size(), 6u);
  EXPECT_EQ(r[1].summary, "b1 beside another");  // b1 and b2 started together
  EXPECT_EQ(max_at_once_, 2);                    // 4 ready stages, 2 slots
  EXPECT_EQ(pool.peak(), 2);
  for (const StageReport& report : r) EXPECT_TRUE(report.ran) << report.name;
  EXPECT_EQ(r[5].summary, "c 1");
  // Every line is whole; c starts only after b1 and b2 are done.
  size_t c_running = 0, b1_done = 0, b2_done = 0, c_done = 0;
  for (size_t i = 0; i < lines_.size(); ++i) {
    if (lines_[i].rfind("[6/6] c: running", 0) == 0) c_running = i;
    if (lines_[i].rfind("[2/6] b1 done in", 0) == 0) b1_done = i;
    if (lines_[i].rfind("[3/6] b2 done in", 0) == 0) b2_done = i;
    if (lines_[i].rfind("[6/6] c done in 00:00:00 (c 1)", 0) == 0) c_done = i;
  }
  EXPECT_GT(c_running, b1_done);
  EXPECT_GT(c_running, b2_done);
  EXPECT_GT(c_done, c_running);
  EXPECT_EQ(lines_.size(), 12u);
  // The last line (c's, or b3's or b4's when c overtook them) has no ETA.
  EXPECT_EQ(lines_.back().find("pipeline ETA"), std::string::npos) << lines_.back();
  // A second run keeps every stage.
  for (const StageReport& report : run_wide(pool)) EXPECT_FALSE(report.ran) << report.name;
}

TEST_F(ConcurrentPipeline, OnePoolSlotRunsThemOneAtATime) {
  SlotPool pool(1);
  const std::vector<StageReport> r = run_wide(pool);
  EXPECT_EQ(max_at_once_, 1);
  EXPECT_EQ(r[1].summary, "b1 alone");
}

TEST_F(ConcurrentPipeline, AFailedStageLetsThoseBesideItFinishAndTheNextRunResumesThere) {
  failing_ = "b2";
  SlotPool pool(2);
  EXPECT_THROW(run_wide(pool), Error);
  const std::string text = read_file(state());
  EXPECT_NE(text.find("\"b1\""), std::string::npos) << text;  // ran beside b2: recorded
  EXPECT_EQ(text.find("\"b2\""), std::string::npos) << text;
  EXPECT_EQ(text.find("\"c\""), std::string::npos) << text;  // reads b2: never started
  EXPECT_EQ(runs_.count("c"), 0u);
  failing_.clear();
  const std::vector<StageReport> r = run_wide(pool);
  EXPECT_FALSE(r[0].ran);
  EXPECT_FALSE(r[1].ran);
  EXPECT_TRUE(r[2].ran);
  EXPECT_TRUE(r[5].ran);
  EXPECT_EQ(runs_["a"], 1);
  EXPECT_EQ(runs_["b1"], 1);
}

TEST(FormatDuration, RoundsToTheSecond) {
  EXPECT_EQ(format_duration(0.4), "00:00:00");
  EXPECT_EQ(format_duration(59.5), "00:01:00");
  EXPECT_EQ(format_duration(3 * 3600 + 61), "03:01:01");
}

}  // namespace
}  // namespace procspace::train
