// The resumable stage runner behind `procspace pipeline`: a stage's output is kept when the state file
// records the same key (its options and those of the stages it reads), its output on disk is valid and none
// of the stages it reads ran again; otherwise it runs and the state file records it.
#pragma once
#include <functional>
#include <string>
#include <vector>

namespace procspace::train {

struct PipelineStage {
  std::string name;
  std::string key;                        // its options, as text
  std::vector<std::string> inputs = {};   // earlier stages whose outputs it reads
  std::function<void()> valid = {};       // throws (any std::exception) naming what is wrong on disk
  std::function<std::string()> run = {};  // writes its output atomically; returns a one-line summary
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
};

// Runs `stages` in order against the state file at `state_path` ({"format": "procspace-pipeline",
// "version": 1, "stages": {NAME: {"key", "seconds", "summary"}}}), written atomically before and after each
// stage that runs. Throws Error for a stage list with a repeated name or an input that is no earlier stage,
// and whatever a stage's run() throws (that stage is then missing from the state file).
std::vector<StageReport> run_pipeline(const std::vector<PipelineStage>& stages, const std::string& state_path,
                                      const PipelineLog& log = {});

// Seconds as hh:mm:ss, rounded to the nearest second.
std::string format_duration(double seconds);

}  // namespace procspace::train
