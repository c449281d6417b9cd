// `procspace pipeline` and `procspace grid`, run as the built binary at tiny sizes: stages, resume,
// validation of kept outputs, Ctrl-C, and the comparison sheets.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_test_support.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

// Tiny sizes: 12 shapes, a few epochs, 2 folds, a 2^3 eq. 7 and latent-quality grid, 4 yardstick shapes,
// 2x2 slices of 32-pixel tiles.
std::string tiny_pipeline(int epochs = 4, int search_epochs = 2) {
  return "pipeline containers --target 12 --max-iter 2 --threads 1 --parallel 1 --epochs " +
         std::to_string(epochs) + " --search-epochs " + std::to_string(search_epochs) +
         " --folds 2 --cv-epochs 2 --densities 2 --latent-grid 2 --yardstick 4 --grid-count 2 --tile 32";
}

class TrainCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(procspace_binary())) return;
    dir_ = fs::temp_directory_path() / ("procspace_train_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    first_ = run_procspace(tiny_pipeline() + " --out " + (dir_ / "run").string());
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }
  void SetUp() override {
    if (!fs::exists(procspace_binary()))
      GTEST_SKIP() << "procspace binary not built in " << PROCSPACE_BINARY_DIR;
  }
  static fs::path run_dir() { return dir_ / "run"; }
  // A new run folder holding the first run's dataset and state, so its dataset stage is kept.
  static fs::path with_the_first_dataset(const std::string& name) {
    const fs::path dir = dir_ / name;
    fs::create_directories(dir);
    fs::copy(run_dir() / "dataset", dir / "dataset", fs::copy_options::recursive);
    fs::copy(run_dir() / "pipeline.json", dir / "pipeline.json");
    return dir;
  }
  static fs::path dir_;
  static RunResult first_;
};
fs::path TrainCli::dir_;
RunResult TrainCli::first_;

TEST_F(TrainCli, PipelineWritesEveryStageOutputAndASummary) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  for (const char* name : {"dataset/manifest.json", "dataset/params.npy", "dataset/features.npy",
                           "bundle/manifest.json", "bundle/weights.bin", "baseline/manifest.json",
                           "c-search.json", "cv.json", "eval.json", "pipeline.json"})
    EXPECT_TRUE(fs::is_regular_file(run_dir() / name)) << name;
  for (const char* name : {"loss.png", "c-search.png", "baseline-loss.png", "dn.png", "reach.png",
                           "grid-slice.png", "grid-line.png"})
    EXPECT_GT(png_size(run_dir() / name).first, 0) << name;
  for (const char* stage : {"[1/7] dataset", "[2/7] c-search", "[3/7] bundle", "[4/7] baseline", "[5/7] cv",
                            "[6/7] eval", "[7/7] grids"})
    EXPECT_NE(first_.output.find(stage), std::string::npos) << stage;
  EXPECT_NE(first_.output.find("stage"), std::string::npos);  // the summary table's header
  // Its log is a pipe here: whole progress lines, never a line redrawn with '\r'.
  EXPECT_EQ(first_.output.find('\r'), std::string::npos);
  EXPECT_NE(first_.output.find("epoch    4/4"), std::string::npos) << first_.output;
  // The run's ETA: on the stage lines once a stage is done, and on the lines within a stage.
  EXPECT_NE(first_.output.find("[3/7] bundle: running (not done yet); pipeline ETA "), std::string::npos)
      << first_.output;
  EXPECT_NE(first_.output.find("[5/7] cv done in "), std::string::npos) << first_.output;
  EXPECT_NE(first_.output.find("fold 1/2: e_total"), std::string::npos) << first_.output;
  EXPECT_NE(first_.output.find("(1/8, ETA "), std::string::npos) << first_.output;
  const std::string cv = slurp(run_dir() / "cv.json");
  EXPECT_NE(cv.find("\"normalized\""), std::string::npos);
  EXPECT_NE(cv.find("\"params\": 1.0"), std::string::npos);
  const std::string eval = slurp(run_dir() / "eval.json");
  EXPECT_NE(eval.find("\"D_N\""), std::string::npos);
  EXPECT_NE(eval.find("\"D_N_relative\""), std::string::npos);
  EXPECT_NE(eval.find("\"latent_quality\""), std::string::npos);
  EXPECT_NE(eval.find("\"mean_reach\""), std::string::npos);
  // The slice sheet: ours and the baseline side by side, so wider than tall.
  const auto [w, h] = png_size(run_dir() / "grid-slice.png");
  EXPECT_GT(w, h);
}

TEST_F(TrainCli, RerunKeepsValidStagesAndRedoesADamagedOne) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const RunResult again = run_procspace(tiny_pipeline() + " --out " + run_dir().string());
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(again.output.find("running"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("valid output kept"), std::string::npos);

  // A damaged cv.json (the file exists, but does not validate) is redone; stages that do not read it are
  // kept.
  { std::ofstream(run_dir() / "cv.json") << "{\"folds\": 2, \"normalized\": {"; }
  const RunResult redo = run_procspace(tiny_pipeline() + " --out " + run_dir().string());
  ASSERT_EQ(redo.code, 0) << redo.output;
  EXPECT_NE(redo.output.find("[5/7] cv: running"), std::string::npos) << redo.output;
  EXPECT_NE(redo.output.find("[3/7] bundle: valid output kept"), std::string::npos) << redo.output;
  EXPECT_NE(redo.output.find("[6/7] eval: valid output kept"), std::string::npos) << redo.output;
  EXPECT_NE(slurp(run_dir() / "cv.json").find("\"normalized\""), std::string::npos);

  // Other options for a stage redo it and the stages that read its output.
  const RunResult other = run_procspace(tiny_pipeline(3) + " --out " + run_dir().string());
  ASSERT_EQ(other.code, 0) << other.output;
  EXPECT_NE(other.output.find("[1/7] dataset: valid output kept"), std::string::npos) << other.output;
  EXPECT_NE(other.output.find("[3/7] bundle: running"), std::string::npos) << other.output;
  EXPECT_NE(other.output.find("[6/7] eval: running"), std::string::npos) << other.output;
}

// Starts `procspace ARGS` with stdout and stderr into `log`; its pid.
pid_t spawn_logged(const std::string& arguments, const std::string& log) {
  std::vector<std::string> args{procspace_binary()};
  std::istringstream words(arguments);
  for (std::string w; words >> w;) args.push_back(w);
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int spawned = ::posix_spawn(&pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return spawned == 0 ? pid : -1;
}

// Waits up to a minute until `log` holds every one of `texts` (the pipeline flushes its stage lines); on
// time out, kills `pid`.
bool wait_for_lines(pid_t pid, const std::string& log, const std::vector<std::string>& texts) {
  for (int i = 0; i < 600; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string text = slurp(log);
    bool all = true;
    for (const std::string& t : texts) all = all && text.find(t) != std::string::npos;
    if (all) return true;
  }
  ::kill(pid, SIGKILL), ::waitpid(pid, nullptr, 0);
  return false;
}

TEST_F(TrainCli, CtrlCInAStageLeavesNoStageOutput) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const fs::path dir = with_the_first_dataset("cancel");
  // Long c search epochs keep the c-search stage busy until the signal comes.
  const std::string out = (dir / "log.txt").string();
  const pid_t pid = spawn_logged(tiny_pipeline(4, 100000) + " --out " + dir.string(), out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_lines(pid, out, {"c-search: running"})) << slurp(out);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << slurp(out);
  EXPECT_EQ(WEXITSTATUS(status), 2) << slurp(out);
  EXPECT_NE(slurp(out).find("cancelled"), std::string::npos) << slurp(out);
  EXPECT_FALSE(fs::exists(dir / "bundle"));
  EXPECT_FALSE(fs::exists(dir / "c-search.png"));
  EXPECT_FALSE(fs::exists(dir / "c-search.json"));
  const std::string state = slurp(dir / "pipeline.json");
  EXPECT_EQ(state.find("\"c-search\""), std::string::npos) << state;
  // (The copied state's later records stay: their keys hold the first run's c-search key, so they run again.)
  EXPECT_NE(state.find("\"dataset\""), std::string::npos) << state;
}

// With --parallel 2 the bundle's and the baseline's trainings run beside cv's folds (cv reads only the c
// search's c); the results are those of --parallel 1, byte for byte, and a run killed while cv runs resumes
// with the bundle and the baseline kept.
TEST_F(TrainCli, BundleAndBaselineTrainBesideCvAndAKilledRunResumes) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const fs::path dir = with_the_first_dataset("overlap");
  std::string parallel = tiny_pipeline();
  parallel.replace(parallel.find("--parallel 1"), 12, "--parallel 2");
  // Long cv epochs keep cv busy: the bundle and the baseline finish while it runs; then the run is killed.
  std::string long_cv = parallel;
  long_cv.replace(long_cv.find("--cv-epochs 2"), 13, "--cv-epochs 100000");
  const std::string out = (dir / "log.txt").string();
  const pid_t pid = spawn_logged(long_cv + " --out " + dir.string(), out);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(wait_for_lines(pid, out, {"[3/7] bundle done in", "[4/7] baseline done in"})) << slurp(out);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  ASSERT_EQ(::waitpid(pid, nullptr, 0), pid);
  const std::string log = slurp(out);
  EXPECT_EQ(log.find("[5/7] cv done"), std::string::npos) << log;  // the bundle was done first
  EXPECT_LT(log.find("[5/7] cv: running"), log.find("[3/7] bundle done in")) << log;
  std::string state = slurp(dir / "pipeline.json");
  for (const char* stage : {"\"c-search\"", "\"bundle\"", "\"baseline\""})
    EXPECT_NE(state.find(stage), std::string::npos) << stage << state;
  EXPECT_EQ(state.find("\"cv\""), std::string::npos) << state;

  const RunResult resumed = run_procspace(parallel + " --out " + dir.string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  for (const char* line : {"[2/7] c-search: valid output kept", "[3/7] bundle: valid output kept",
                           "[4/7] baseline: valid output kept", "[5/7] cv: running"})
    EXPECT_NE(resumed.output.find(line), std::string::npos) << line << resumed.output;
  EXPECT_EQ(resumed.output.find('\r'), std::string::npos);
  // The same numbers as a run one training at a time (from the same dataset).
  const fs::path serial = with_the_first_dataset("serial");
  const RunResult one = run_procspace(tiny_pipeline() + " --out " + serial.string());
  ASSERT_EQ(one.code, 0) << one.output;
  for (const char* file : {"c-search.json", "bundle/weights.bin", "baseline/weights.bin", "cv.json"})
    EXPECT_EQ(slurp(dir / file), slurp(serial / file)) << file;
}

TEST_F(TrainCli, GridDrawsALineOfOursAboveTheBaseline) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const fs::path png = dir_ / "line.png";
  const RunResult r = run_procspace(
      "grid " + (run_dir() / "bundle").string() + " --baseline " + (run_dir() / "baseline").string() +
      " --direction 0.5,0.63,0.59 --count 3 " + "--size 32 --out " + png.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto [w, h] = png_size(png);
  const auto [w1, h1] = [&] {
    const fs::path one = dir_ / "line1.png";
    const RunResult s = run_procspace("grid " + (run_dir() / "bundle").string() +
                                      " --direction 0.5,0.63,0.59 --count 3 --size 32 --out " + one.string());
    EXPECT_EQ(s.code, 0) << s.output;
    return png_size(one);
  }();
  EXPECT_EQ(w, w1);
  EXPECT_GT(h, 2 * h1);  // two rows and the gap
  EXPECT_GE(w1, 3 * 32);
}

TEST_F(TrainCli, GridRejectsABadDirectionNamingIt) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const RunResult r = run_procspace("grid " + (run_dir() / "bundle").string() + " --direction 1,x,0 --out " +
                                    (dir_ / "bad.png").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--direction"), std::string::npos) << r.output;
  const RunResult zero = run_procspace("grid " + (run_dir() / "bundle").string() +
                                       " --direction 0,0,0 --out " + (dir_ / "bad.png").string());
  EXPECT_EQ(zero.code, 2);
  EXPECT_NE(zero.output.find("non-zero"), std::string::npos) << zero.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad.png"));
}

// cv --c-from reads the pipeline's c-search.json; a damaged one is refused, naming what is wrong.
TEST_F(TrainCli, CvRefusesADamagedCSearchNamingTheField) {
  ASSERT_EQ(first_.code, 0) << first_.output;
  const std::string head = R"({"format": "procspace-c-search", "version": 1, )";
  const std::vector<std::pair<std::string, std::string>> cases{
      {head + R"("c": -1, "steps": [{"c": 1, "objective": 1, "param_mse": 1, "feature_mse": 1}]})",
       "'c' is -1"},
      {head + R"("c": 1})", "steps"},
      {head + R"("c": 1, "steps": []})", "'steps' is empty"},
      {head + R"("c": 1, "steps": [{"c": 1, "objective": "x", "param_mse": 1, "feature_mse": 1}]})",
       "steps[0]"},
      {R"({"format": "procspace-bundle", "version": 1, "c": 1, "steps": []})", "no procspace c search"}};
  for (const auto& [text, message] : cases) {
    const fs::path file = dir_ / "bad-c-search.json";
    { std::ofstream(file) << text; }
    const RunResult r = run_procspace("cv " + (run_dir() / "dataset").string() + " --folds 2 --c-from " +
                                      file.string() + " --json " + (dir_ / "bad-cv.json").string());
    EXPECT_NE(r.code, 0) << text;
    EXPECT_NE(r.output.find(message), std::string::npos) << text << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "bad-cv.json")) << text;
  }
}

}  // namespace
