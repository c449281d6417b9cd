#include "procspace/train/pipeline.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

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

PipelineEta::PipelineEta(std::function<double()> now) : now_(std::move(now)) {
  if (!now_) {
    const auto origin = std::chrono::steady_clock::now();
    now_ = [origin] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - origin).count();
    };
  }
}

void PipelineEta::plan(std::vector<double> weights) {
  const std::lock_guard<std::mutex> lock(mutex_);
  weights_ = std::move(weights);
  stage_ = 0, running_ = false, fraction_ = 0.0, done_weight_ = 0.0, done_seconds_ = 0.0;
}

void PipelineEta::start(size_t stage) {
  const std::lock_guard<std::mutex> lock(mutex_);
  stage_ = stage, running_ = stage < weights_.size(), fraction_ = 0.0, stage_start_ = now_();
}

void PipelineEta::finish() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!running_) return;
  done_weight_ += weights_[stage_];
  done_seconds_ += now_() - stage_start_;
  running_ = false, ++stage_;
}

void PipelineEta::progress(double fraction) {
  const std::lock_guard<std::mutex> lock(mutex_);
  fraction_ = std::isfinite(fraction) ? std::clamp(fraction, 0.0, 1.0) : 0.0;
}

double PipelineEta::seconds_left() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  double after = 0.0;  // the weight of the stages after the running one (or after the last done)
  for (size_t k = running_ ? stage_ + 1 : stage_; k < weights_.size(); ++k) after += weights_[k];
  const double stage_seconds = running_ ? now_() - stage_start_ : 0.0;
  const double stage_weight = running_ ? weights_[stage_] * fraction_ : 0.0;
  const double measured_weight = done_weight_ + stage_weight;
  if (measured_weight <= 0.0) return -1.0;
  // The running stage's time counts once it has told a share done.
  const double per_weight = (done_seconds_ + (fraction_ > 0.0 ? stage_seconds : 0.0)) / measured_weight;
  // The running stage by its own rate once under way, else by the run's.
  const double stage_left = !running_         ? 0.0
                            : fraction_ > 0.0 ? stage_seconds * (1.0 - fraction_) / fraction_
                                              : per_weight * weights_[stage_] - stage_seconds;
  return std::max(0.0, stage_left) + per_weight * after;
}

std::string PipelineEta::text() const {
  const double left = seconds_left();
  return left < 0.0 ? std::string() : "pipeline ETA " + format_duration(left);
}

std::string format_duration(double seconds) {
  const int s = static_cast<int>(seconds + 0.5);
  return fmt::format("{:02}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::vector<StageReport> run_pipeline(const std::vector<PipelineStage>& stages, const std::string& state_path,
                                      const PipelineLog& log) {
  check_stages(stages);
  nlohmann::json state = read_state(state_path, log);
  const auto save_state = [&] {
    write_file_atomically(
        state_path,
        nlohmann::json{{"format", "procspace-pipeline"}, {"version", 1}, {"stages", state}}.dump(2) + "\n");
  };
  const auto print = [&](const std::string& line) {
    if (log.stage) log.stage(line);
  };
  // Which stages run (decided before any runs, as each depends only on the state file and the stages
  // before it), so the ETA knows the plan.
  std::map<std::string, std::string> full_key;  // stage -> its key with those of its inputs
  std::vector<std::string> reasons;             // why each stage runs, "" where its output is kept
  std::set<std::string> will_run;
  std::vector<double> weights;
  for (const PipelineStage& stage : stages) {
    std::string key = stage.key, rerun_input;
    for (const std::string& input : stage.inputs) {
      key += "; " + input + ": " + full_key.at(input);
      if (will_run.count(input)) rerun_input = input;
    }
    full_key[stage.name] = key;
    reasons.push_back(rerun_reason(stage, state, key, rerun_input));
    if (!reasons.back().empty()) will_run.insert(stage.name), weights.push_back(stage.weight);
  }
  PipelineEta own_eta;
  PipelineEta& eta = log.eta ? *log.eta : own_eta;
  eta.plan(weights);
  const auto with_eta = [&](std::string line) {
    const std::string text = eta.text();
    return text.empty() ? line : line + "; " + text;
  };
  std::vector<StageReport> reports;
  size_t planned = 0;
  for (size_t i = 0; i < stages.size(); ++i) {
    const PipelineStage& stage = stages[i];
    const std::string& key = full_key.at(stage.name);
    const std::string step = fmt::format("[{}/{}] {}", i + 1, stages.size(), stage.name);
    const std::string& reason = reasons[i];
    if (reason.empty()) {
      const nlohmann::json& recorded = state[stage.name];
      const std::string summary = recorded.value("summary", "");
      print(fmt::format("{}: valid output kept ({})", step, summary));
      reports.push_back({stage.name, false, summary, recorded.value("seconds", 0.0)});
      continue;
    }
    eta.start(planned++);
    print(with_eta(fmt::format("{}: running ({})", step, reason)));
    state.erase(stage.name);
    save_state();
    const auto start = std::chrono::steady_clock::now();
    const std::string summary = stage.run ? stage.run() : std::string();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state[stage.name] = {{"key", key}, {"seconds", seconds}, {"summary", summary}};
    save_state();
    eta.finish();
    const std::string done = fmt::format("{} done in {} ({})", step, format_duration(seconds), summary);
    print(planned < weights.size() ? with_eta(done) : done);
    reports.push_back({stage.name, true, summary, seconds});
  }
  return reports;
}

}  // namespace procspace::train
