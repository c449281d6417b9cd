// The resumable stage runner behind `procspace pipeline`: a stage's output is kept when the state file
// records the same key (its options and those of the stages it reads), its output on disk is valid and none
// of the stages it reads ran again; otherwise it runs and the state file records it. Given a SlotPool, stages
// run concurrently, each as soon as the stages it reads are done, on the pool's shared budget of cores.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace procspace::train {

struct PipelineStage {
  std::string name;
  std::string key;                        // its options, as text
  std::vector<std::string> inputs = {};   // earlier stages whose outputs it reads
  std::function<void()> valid = {};       // throws (any std::exception) naming what is wrong on disk
  std::function<std::string()> run = {};  // writes its output atomically; returns a one-line summary
  double weight = 1.0;                    // its expected share of a run's work, for the ETA (> 0)
  // Slots of the run's SlotPool it holds while it runs (its own threads); 0 for a stage whose tasks take
  // theirs one by one (a shard executor on the same pool).
  int slots = 0;
};

// A budget of `size` slots (cores) shared by concurrent stages and the tasks of their shard executors:
// acquire() blocks until its slots are free and serves requests in the order they came (a request for two
// is not starved by a stream of single ones). Thread safe.
class SlotPool {
 public:
  explicit SlotPool(int size);
  int size() const { return size_; }
  void acquire(int slots);  // clamped to [1, size()]
  void release(int slots);  // as acquired
  int peak() const;         // the most slots held at once so far

 private:
  const int size_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  int used_ = 0, peak_ = 0;
  uint64_t next_ticket_ = 0, serving_ = 0;
};

// Holds slots of a pool (none for a null pool) for its lifetime.
class SlotLease {
 public:
  SlotLease(SlotPool* pool, int slots);
  ~SlotLease();
  SlotLease(const SlotLease&) = delete;
  SlotLease& operator=(const SlotLease&) = delete;

 private:
  SlotPool* pool_;
  int slots_;
};

// The time a pipeline run has left: the planned work not yet done (the weights of the stages that will run,
// less the finished ones and the told shares of the running ones) at the rate the run has done work so far
// (the work done over the seconds it has been running a stage; with stages running at once, their combined
// rate), but, while one stage runs alone, no less than it needs at the rate it has had since (weights guessed
// wrong for the options at hand are corrected by the stage that runs). Thread safe.
class PipelineEta {
 public:
  // `now` gives seconds on a steady clock (default: std::chrono::steady_clock).
  explicit PipelineEta(std::function<double()> now = {});
  void plan(std::vector<std::pair<std::string, double>> weights);  // stage -> weight, of those that will run
  void start(const std::string& stage);                            // a planned stage starts
  void finish(const std::string& stage);                           // ... is done
  void progress(const std::string& stage, double fraction);        // its share done, clamped to [0, 1]
  // Seconds left, or a negative value while nothing has been measured (no stage done or share told).
  double seconds_left() const;
  std::string text() const;  // "pipeline ETA hh:mm:ss", or "" while not known
  bool finished() const;     // every planned stage is done

 private:
  struct Planned {
    std::string name;
    double weight = 0.0, fraction = 0.0;  // fraction 1: done
    bool running = false;
  };
  Planned* find(const std::string& stage);
  double busy_seconds() const;  // with the mutex held
  void mark_alone();            // after a start or finish, with the mutex held

  std::function<double()> now_;
  mutable std::mutex mutex_;
  std::vector<Planned> stages_;
  int running_ = 0;
  double busy_ = 0.0, busy_since_ = 0.0;  // seconds with a stage running, before the current stretch
  double alone_since_ = 0.0, alone_fraction_ = 0.0;  // the last start or finish; the one running's share then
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

// Runs `stages` against the state file at `state_path` ({"format": "procspace-pipeline", "version": 1,
// "stages": {NAME: {"key", "seconds", "summary"}}}), written atomically before and after each stage that
// runs. Without `slots`, one after the other in order. With them, each stage that must run starts (in a
// thread of its own, holding its PipelineStage::slots of the pool) once every stage it reads is done; stages
// that read none of each other run at once. Throws Error for a stage list with a repeated name or an input
// that is no earlier stage, and the first error a stage's run() throws, once the stages running beside it
// are done (a failed stage and those that read it are missing from the state file; the others are recorded).
// A stage's lines end with "; pipeline ETA hh:mm:ss" once the ETA is known; log.stage is called from one
// thread at a time.
std::vector<StageReport> run_pipeline(const std::vector<PipelineStage>& stages, const std::string& state_path,
                                      const PipelineLog& log = {}, SlotPool* slots = nullptr);

// Seconds as hh:mm:ss, rounded to the nearest second.
std::string format_duration(double seconds);

}  // namespace procspace::train
