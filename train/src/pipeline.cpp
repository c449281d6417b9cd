#include "procspace/train/pipeline.hpp"

#include <fmt/format.h>

#include <chrono>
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
  std::vector<StageReport> reports;
  std::map<std::string, std::string> full_key;  // stage -> its key with those of its inputs
  std::set<std::string> ran;
  for (size_t i = 0; i < stages.size(); ++i) {
    const PipelineStage& stage = stages[i];
    std::string key = stage.key, rerun_input;
    for (const std::string& input : stage.inputs) {
      key += "; " + input + ": " + full_key.at(input);
      if (ran.count(input)) rerun_input = input;
    }
    full_key[stage.name] = key;
    const std::string step = fmt::format("[{}/{}] {}", i + 1, stages.size(), stage.name);
    const std::string reason = rerun_reason(stage, state, key, rerun_input);
    if (reason.empty()) {
      const nlohmann::json& recorded = state[stage.name];
      const std::string summary = recorded.value("summary", "");
      print(fmt::format("{}: valid output kept ({})", step, summary));
      reports.push_back({stage.name, false, summary, recorded.value("seconds", 0.0)});
      continue;
    }
    print(fmt::format("{}: running ({})", step, reason));
    state.erase(stage.name);
    save_state();
    const auto start = std::chrono::steady_clock::now();
    const std::string summary = stage.run ? stage.run() : std::string();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    state[stage.name] = {{"key", key}, {"seconds", seconds}, {"summary", summary}};
    save_state();
    ran.insert(stage.name);
    print(fmt::format("{} done in {} ({})", step, format_duration(seconds), summary));
    reports.push_back({stage.name, true, summary, seconds});
  }
  return reports;
}

}  // namespace procspace::train
