// The resumable stage runner behind `procspace pipeline`: a stage's output is kept when the state file
// records the same key (its options and those of the stages it reads), its output on disk is valid and none
// of the stages it reads ran again; otherwise it runs and the state file records it.
#pragma once
#include <functional>
#include <mutex>
#include <string>
#include <vector>

namespace procspace::train {

struct PipelineStage {
  std::string name;
  std::string key;                        // its options, as text
  std::vector<std::string> inputs = {};   // earlier stages whose outputs it reads
  std::function<void()> valid = {};       // throws (any std::exception) naming what is wrong on disk
  std::function<std::string()> run = {};  // writes its output atomically; returns a one-line summary
  double weight = 1.0;                    // its expected share of a run's time, for the ETA (> 0)
};

// The time a pipeline run has left: the running stage's own rate (its time so far over its share done),
// then the stages after it by their weights at the seconds per weight the run has taken so far. Thread safe.
class PipelineEta {
 public:
  // `now` gives seconds on a steady clock (default: std::chrono::steady_clock).
  explicit PipelineEta(std::function<double()> now = {});
  void plan(std::vector<double> weights);  // of the stages that will run, in order
  void start(size_t stage);                // planned stage `stage` (from 0) starts
  void finish();                           // the running stage is done
  void progress(double fraction);          // of the running stage done, clamped to [0, 1]
  // Seconds left, or a negative value while nothing has been measured (no stage done or under way).
  double seconds_left() const;
  std::string text() const;  // "pipeline ETA hh:mm:ss", or "" while not known

 private:
  std::function<double()> now_;
  mutable std::mutex mutex_;
  std::vector<double> weights_;
  size_t stage_ = 0;
  bool running_ = false;
  double fraction_ = 0.0, stage_start_ = 0.0, done_weight_ = 0.0, done_seconds_ = 0.0;
};

struct StageReport {
  std::string name;
  bool ran = false;      // false: its output was kept
  std::string summary;   // what run() returned (recorded in the state file for a kept stage)
  double seconds = 0.0;  // its run's wall time (for a kept stage: as recorded)
};

struct PipelineLog {
  std::function<void(const std::string&)> stage = {};    // one line per decision and per finished run
  std::function<void(const std::string&)> warning = {};  // an unreadable state file (then ignored)
  PipelineEta* eta = nullptr;  // told the plan and each stage's start and end (stages tell it their progress)
};

// Runs `stages` in order against the state file at `state_path` ({"format": "procspace-pipeline",
// "version": 1, "stages": {NAME: {"key", "seconds", "summary"}}}), written atomically before and after each
// stage that runs. Throws Error for a stage list with a repeated name or an input that is no earlier stage,
// and whatever a stage's run() throws (that stage is then missing from the state file). A stage's lines end
// with "; pipeline ETA hh:mm:ss" once the ETA is known.
std::vector<StageReport> run_pipeline(const std::vector<PipelineStage>& stages, const std::string& state_path,
                                      const PipelineLog& log = {});

// Seconds as hh:mm:ss, rounded to the nearest second.
std::string format_duration(double seconds);

}  // namespace procspace::train
