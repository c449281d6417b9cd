#include "procspace/train/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"

namespace procspace::train {
namespace {

// The stages recorded in the state file, or none (with a warning) when it cannot be read.
nlohmann::json read_state(const std::string& path, const PipelineLog& log) {
  if (!std::filesystem::exists(path)) return nlohmann::json::object();
  try {
    nlohmann::json stages = parse_json(read_file(path), path).at("stages");
    if (stages.is_object()) return stages;
    throw FormatError(fmt::format("{}: field 'stages' is not an object", path));
  } catch (const std::exception& e) {
    if (log.warning)
      log.warning(
          fmt::format("pipeline: ignoring unreadable {} ({}); every stage is checked again", path, e.what()));
    return nlohmann::json::object();
  }
}

void check_stages(const std::vector<PipelineStage>& stages) {
  std::set<std::string> earlier;
  for (const PipelineStage& stage : stages) {
    for (const std::string& input : stage.inputs)
      if (!earlier.count(input))
        throw Error(
            fmt::format("pipeline stage '{}' reads '{}', which is no earlier stage", stage.name, input));
    if (!earlier.insert(stage.name).second)
      throw Error(fmt::format("pipeline stage '{}' is listed twice", stage.name));
  }
}

// Why `stage` must run, or "" when its recorded output is kept.
std::string rerun_reason(const PipelineStage& stage, const nlohmann::json& state, const std::string& key,
                         const std::string& rerun_input) {
  if (!state.contains(stage.name)) return "not done yet";
  const nlohmann::json& recorded = state[stage.name];
  if (!recorded.is_object() || recorded.value("key", "") != key) return "its options changed";
  if (!rerun_input.empty()) return fmt::format("stage {} ran again", rerun_input);
  try {
    if (stage.valid) stage.valid();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

SlotPool::SlotPool(int size) : size_(std::max(1, size)) {}

void SlotPool::acquire(int slots) {
  slots = std::clamp(slots, 1, size_);
  std::unique_lock<std::mutex> lock(mutex_);
  const uint64_t ticket = next_ticket_++;
  freed_.wait(lock, [&] { return serving_ == ticket && used_ + slots <= size_; });
  used_ += slots;
  peak_ = std::max(peak_, used_);
  ++serving_;
  freed_.notify_all();  // the next ticket may fit too
}

void SlotPool::release(int slots) {
  slots = std::clamp(slots, 1, size_);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    used_ -= slots;
  }
  freed_.notify_all();
}

int SlotPool::peak() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return peak_;
}

SlotLease::SlotLease(SlotPool* pool, int slots) : pool_(slots > 0 ? pool : nullptr), slots_(slots) {
  if (pool_) pool_->acquire(slots_);
}

SlotLease::~SlotLease() {
  if (pool_) pool_->release(slots_);
}

PipelineEta::PipelineEta(std::function<double()> now) : now_(std::move(now)) {
  if (!now_) {
    const auto origin = std::chrono::steady_clock::now();
    now_ = [origin] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - origin).count();
    };
  }
}

PipelineEta::Planned* PipelineEta::find(const std::string& stage) {
  for (Planned& p : stages_)
    if (p.name == stage) return &p;
  return nullptr;
}

void PipelineEta::mark_alone() {
  alone_since_ = now_(), alone_fraction_ = 0.0;
  for (const Planned& p : stages_)
    if (p.running) alone_fraction_ = p.fraction;  // read only while one runs
}

double PipelineEta::busy_seconds() const {
  return busy_ + (running_ > 0 ? now_() - busy_since_ : 0.0);
}

void PipelineEta::plan(std::vector<std::pair<std::string, double>> weights) {
  const std::lock_guard<std::mutex> lock(mutex_);
  stages_.clear();
  for (auto& [name, weight] : weights) stages_.push_back({std::move(name), weight});
  running_ = 0, busy_ = 0.0, busy_since_ = 0.0;
}

void PipelineEta::start(const std::string& stage) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Planned* p = find(stage);
  if (!p || p->running) return;
  if (running_++ == 0) busy_since_ = now_();
  p->running = true, p->fraction = 0.0;
  mark_alone();
}

void PipelineEta::finish(const std::string& stage) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Planned* p = find(stage);
  if (!p || !p->running) return;
  p->running = false, p->fraction = 1.0;
  if (--running_ == 0) busy_ += now_() - busy_since_;
  mark_alone();
}

void PipelineEta::progress(const std::string& stage, double fraction) {
  const std::lock_guard<std::mutex> lock(mutex_);
  Planned* p = find(stage);
  if (p && p->running) p->fraction = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
}

double PipelineEta::seconds_left() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  double total = 0.0, done = 0.0, alone_left = 0.0;
  for (const Planned& p : stages_) {
    total += p.weight, done += p.weight * p.fraction;
    // The one stage running, by its rate since it runs alone (beside others it has only part of the cores).
    if (running_ == 1 && p.running && p.fraction > alone_fraction_)
      alone_left = (now_() - alone_since_) * (1.0 - p.fraction) / (p.fraction - alone_fraction_);
  }
  if (done <= 0.0) return -1.0;
  return std::max({0.0, alone_left, busy_seconds() * (total - done) / done});
}

std::string PipelineEta::text() const {
  const double left = seconds_left();
  return left < 0.0 ? std::string() : "pipeline ETA " + format_duration(left);
}

bool PipelineEta::finished() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const Planned& p : stages_)
    if (p.running || p.fraction < 1.0) return false;
  return true;
}

std::string format_duration(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::vector<StageReport> run_pipeline(const std::vector<PipelineStage>& stages, const std::string& state_path,
                                      const PipelineLog& log, SlotPool* slots) {
  check_stages(stages);
  nlohmann::json state = read_state(state_path, log);
  // Which stages run (decided before any runs, as each depends only on the state file and the stages
  // before it), so the ETA knows the plan.
  std::map<std::string, std::string> full_key;  // stage -> its key with those of its inputs
  std::map<std::string, size_t> index;          // stage -> its place in `stages`
  std::vector<std::string> reasons;             // why each stage runs, "" where its output is kept
  std::set<std::string> will_run;
  std::vector<std::pair<std::string, double>> weights;
  for (const PipelineStage& stage : stages) {
    std::string key = stage.key, rerun_input;
    for (const std::string& input : stage.inputs) {
      key += "; " + input + ": " + full_key.at(input);
      if (will_run.count(input)) rerun_input = input;
    }
    index[stage.name] = full_key.size();
    full_key[stage.name] = key;
    reasons.push_back(rerun_reason(stage, state, key, rerun_input));
    if (!reasons.back().empty()) will_run.insert(stage.name), weights.emplace_back(stage.name, stage.weight);
  }
  PipelineEta own_eta;
  PipelineEta& eta = log.eta ? *log.eta : own_eta;
  eta.plan(weights);

  // Everything below that `mutex` guards: the state, its file, the lines, each stage's status.
  std::mutex mutex;
  std::condition_variable changed;
  enum class Status { kWaiting, kRunning, kDone, kFailed };
  std::vector<Status> status(stages.size(), Status::kWaiting);
  std::vector<StageReport> reports(stages.size());
  std::exception_ptr error;
  const auto save_state = [&] {
    write_file_atomically(
        state_path,
        nlohmann::json{{"format", "procspace-pipeline"}, {"version", 1}, {"stages", state}}.dump(2) + "\n");
  };
  const auto print = [&](const std::string& line) {
    if (log.stage) log.stage(line);
  };
  const auto with_eta = [&](std::string line) {
    const std::string text = eta.text();
    return text.empty() ? line : line + "; " + text;
  };
  const auto step = [&](size_t i) { return fmt::format("[{}/{}] {}", i + 1, stages.size(), stages[i].name); };
  // Runs stage i (a kept stage's line and report); its lines and records under the mutex, its work outside.
  const auto run_stage = [&](size_t i) {
    const PipelineStage& stage = stages[i];
    try {
      const SlotLease lease(slots, stage.slots);
      std::chrono::steady_clock::time_point start;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        eta.start(stage.name);
        print(with_eta(fmt::format("{}: running ({})", step(i), reasons[i])));
        state.erase(stage.name);
        save_state();
        start = std::chrono::steady_clock::now();
      }
      const std::string summary = stage.run ? stage.run() : std::string();
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const std::lock_guard<std::mutex> lock(mutex);
      state[stage.name] = {{"key", full_key.at(stage.name)}, {"seconds", seconds}, {"summary", summary}};
      save_state();
      eta.finish(stage.name);
      const std::string done = fmt::format("{} done in {} ({})", step(i), format_duration(seconds), summary);
      print(eta.finished() ? done : with_eta(done));
      reports[i] = {stage.name, true, summary, seconds};
      status[i] = Status::kDone;
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      status[i] = Status::kFailed;
    }
    changed.notify_all();
  };

  std::vector<std::thread> threads;
  std::unique_lock<std::mutex> lock(mutex);
  for (;;) {
    // Start every waiting stage whose inputs are done, in order, unless a stage failed.
    bool running = false, started = false;
    for (size_t i = 0; i < stages.size() && !error; ++i) {
      if (status[i] == Status::kRunning) running = true;
      if (status[i] != Status::kWaiting) continue;
      bool ready = true;
      for (const std::string& input : stages[i].inputs)
        ready = ready && status[index.at(input)] == Status::kDone;
      if (!ready) continue;
      if (reasons[i].empty()) {
        const nlohmann::json& recorded = state[stages[i].name];
        const std::string summary = recorded.value("summary", "");
        print(fmt::format("{}: valid output kept ({})", step(i), summary));
        reports[i] = {stages[i].name, false, summary, recorded.value("seconds", 0.0)};
        status[i] = Status::kDone;
        started = true;
      } else if (!slots) {  // one after the other, here
        status[i] = Status::kRunning;
        lock.unlock();
        run_stage(i);
        lock.lock();
        started = true;
      } else {
        status[i] = Status::kRunning;
        running = started = true;
        threads.emplace_back(run_stage, i);
      }
    }
    if (started) continue;  // a kept or finished stage may make others ready
    for (Status s : status) running = running || s == Status::kRunning;
    if (!running) break;  // all done, or a stage failed and nothing runs beside it
    changed.wait(lock);
  }
  lock.unlock();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return reports;
}

}  // namespace procspace::train
