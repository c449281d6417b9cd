// The simulated participant: drives each interface toward a target model with a documented strategy and
// a seeded model of action time, so a study can be run end to end before people are recruited
// (docs/STUDY.md). Its numbers describe the simulation, never users: participants are marked simulated.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "procspace/models/error.hpp"
#include "procspace/study/study_db.hpp"

namespace procspace::study {

// Seconds one action takes: a log-normal draw (median, log_sd) times the participant's speed factor
// exp(N(0, speed_log_sd)), fixed per participant.
struct TimeModel {
  double arrow_median_s = 3.0;   // look at the six arrow thumbnails, click one
  double step_median_s = 2.0;    // change the step size
  double slider_median_s = 4.0;  // drag one slider, look at the result
  double map_median_s = 5.0;     // scan the map's icons, click one (or zoom)
  double done_median_s = 5.0;    // decide the model is finished, press Done
  double log_sd = 0.35;
  double speed_log_sd = 0.25;
  double likert_median_s = 4.0;  // one questionnaire answer
};

struct SimulationOptions {
  uint64_t seed = 1;
  TimeModel time;
  // The simulated eye: it compares two models by the RMS of their normalized parameter differences plus
  // N(0, perception_sd), drawn for each look.
  double perception_sd = 0.002;
  double good_enough_rms = 0.03;  // stops a task once the perceived distance to its target is below this
  double satisfied_rms = 0.08;    // "satisfied with the replica" when the perceived distance is below this
  int max_actions = 1500;         // per task, besides the time limit
  int map_landmarks = 48;         // catalog models that are the KDE map's landmarks (plus the presets)
  // Called after each event written, with how many this run wrote (tests kill the process here).
  std::function<void(int64_t written)> on_event;
  // Called when a participant starts: (index, total).
  std::function<void(size_t index, size_t total)> progress;
};

struct SimulationSummary {
  size_t participants_added = 0;
  size_t participants_resumed = 0;  // unfinished simulated participants completed by this run
  int64_t events_written = 0;
  int64_t events_already_there = 0;  // replayed events a previous, interrupted run had written
};

// Binds `study` to db (it must be the db's study if one is bound), finishes every unfinished simulated
// participant that no other process runs (replaying its seeded run: events already written are skipped,
// nothing is duplicated), then claims simulated participants until the db holds `participants` of them.
// Several processes may run it on one PostgreSQL study at once: each participant runs in one of them, and
// the rows are those of one process running them all. bundle_dir: the trained bundle
// for the navigation interface. Throws Error subclasses naming the file or option that is wrong.
SimulationSummary simulate_study(StudyDb& db, const Study& study, const std::string& bundle_dir,
                                 size_t participants, const SimulationOptions& options = {});

}  // namespace procspace::study
