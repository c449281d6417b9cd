// The study report (Yumer et al. 2015, Table 2, Figures 8 and 12): per group and task the time (mean, sd),
// replica distance to the original in features and parameters, satisfaction; questionnaire means and sd;
// CSV tables, a Markdown summary, charts (PNG, SVG, CSV) and an HTML page. Simulated participants are
// reported apart, labelled so.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "procspace/study/study_db.hpp"

namespace procspace::study {

// Mean and sample standard deviation (n - 1 in the denominator; 0 for n < 2).
struct Stat {
  size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;
};
Stat stat(const std::vector<double>& values);

// One (group, population, task) row. A population is "simulated" or "participants" (people).
struct TaskStats {
  std::string group;
  bool simulated = false;
  int task_index = 0;
  TaskKind kind = TaskKind::kDesign;
  Interface interface = Interface::kNavigation;
  size_t unfinished = 0;     // started, not ended
  Stat minutes;              // ended - started, finished tasks only
  Stat param_distance;       // replicate: RMS of normalized parameter differences to the target
  Stat feature_distance;     // replicate: FeatureExtractor::distance to the target (chi-square sum)
  size_t satisfied_yes = 0;  // replicate tasks that asked
  size_t satisfied_asked = 0;
  double satisfied_percent() const { return satisfied_asked ? 100.0 * satisfied_yes / satisfied_asked : 0.0; }
};

struct ItemStats {
  std::string item_id;
  std::string interface;  // "" for an item asked once
  bool simulated = false;
  Stat value;
};

struct Report {
  Study study;
  size_t people = 0;
  size_t simulated = 0;
  std::vector<TaskStats> tasks;
  std::vector<ItemStats> items;
};

struct ReportOptions {
  bool features = true;     // feature distances and the image pairs (needs the offscreen renderer)
  int pair_size = 160;      // pixels per model in pairs.png
  int pairs_per_group = 6;  // designed-vs-replica pairs drawn per group
  std::function<void(const std::string& what)> progress;
};

// Computes the numbers (rendering meshes for feature distances when options.features).
Report compute_report(const StudyDb& db, const ReportOptions& options = {});

// Writes DIR/tasks.csv (one row per participant task), DIR/summary.csv (one row per TaskStats and metric),
// DIR/questionnaire.csv, DIR/summary.md (Table 2 style), the figures DIR/times, distances and likert (.png,
// .svg, .csv), with features DIR/pairs.png, and DIR/report.html showing them all. Every file atomically.
Report write_report(const StudyDb& db, const std::string& dir, const ReportOptions& options = {});

// One CSV row per event (R / Python): participant, group, simulated, task, kind, interface, seq, time,
// pane, action, latent and params (JSON arrays). Returns the number of rows.
size_t export_events_csv(const StudyDb& db, const std::string& path);

// RFC 4180 quoting when needed.
std::string csv_field(const std::string& text);

}  // namespace procspace::study
