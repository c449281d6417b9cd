// Shared helpers of the study tests: fresh database paths and a small, fast study.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "procspace/study/simulate.hpp"
#include "procspace/study/study.hpp"

namespace procspace::study::testing {

// A fresh database path in this process's own folder: ctest runs test processes in parallel, and two of
// them sharing a suite's reference database would write it at once.
inline std::string fresh_db(const std::string& name) {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/study/" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

inline std::string shipped_bundle() {
  return std::string(PROCSPACE_SOURCE_DIR) + "/data/bundles/containers";
}

// The default study with fewer Likert items, and options that keep each task to a few dozen actions.
inline Study small_study() {
  Study s = default_study("containers");
  s.questionnaire.items.resize(2);
  return s;
}
inline SimulationOptions fast_options(uint64_t seed = 3) {
  SimulationOptions o;
  o.seed = seed;
  o.max_actions = 40;
  return o;
}

// What must survive a kill or a move to another store: every event of every participant task with its
// time relative to the DB's epoch, sorted.
using EventKey =
    std::tuple<std::string, int, int64_t, int64_t, std::string, std::string, std::vector<double>>;
inline std::vector<EventKey> event_keys(const StudyDb& db) {
  std::vector<EventKey> out;
  const int64_t epoch = db.epoch_ms();
  for (const Event& e : db.events())
    out.emplace_back(e.participant_id, e.task_index, e.seq, e.timestamp_ms - epoch, e.pane, e.action,
                     e.params);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace procspace::study::testing
