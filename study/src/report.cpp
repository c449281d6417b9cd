#include "procspace/study/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/image.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/train/plot.hpp"
#include "procspace/train/report.hpp"

namespace procspace::study {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using train::Rgb;

// Figure 8's colours: red for the latent explorer ("our system"), blue for the sliders (conventional).
Rgb colour(Interface interface) {
  switch (interface) {
    case Interface::kNavigation:
      return {214, 39, 40};
    case Interface::kSliders:
      return {31, 119, 180};
    case Interface::kMap:
      return {44, 160, 44};
  }
  return {128, 128, 128};
}

const char* short_name(Interface interface) {
  switch (interface) {
    case Interface::kNavigation:
      return "nav";
    case Interface::kSliders:
      return "sliders";
    case Interface::kMap:
      return "map";
  }
  return "?";
}

double rms(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.empty())
    throw FormatError(fmt::format("a replica has {} parameters, its target {}", a.size(), b.size()));
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(sum / double(a.size()));
}

std::string population(bool simulated) {
  return simulated ? "simulated" : "participants";
}

std::string num(double v, int digits = 2) {
  return fmt::format("{:.{}f}", v, digits);
}

// The sample sd needs two values: with one it is shown as "-", not as 0.
std::string sd_text(const Stat& s, int digits = 2) {
  return s.n > 1 ? num(s.sd, digits) : "-";
}

std::string mu_sigma(const Stat& s, int digits = 1) {
  return s.n ? fmt::format("μ = {}, σ = {} (n = {})", num(s.mean, digits), sd_text(s, digits), s.n) : "-";
}

struct TaskOutcome {
  const TaskRow* row = nullptr;
  const ParticipantRow* participant = nullptr;
  double param_distance = -1.0;
  double feature_distance = -1.0;
  const TaskRow* target = nullptr;
};

struct Computed {
  Report report;
  std::vector<TaskRow> tasks;
  std::vector<ParticipantRow> participants;
  std::vector<TaskOutcome> outcomes;  // one per task row
};

Computed compute(const StudyDb& db, const ReportOptions& options) {
  Computed c;
  c.report.study = db.study();
  const Study& study = c.report.study;
  check_rows(db, study);
  const ProceduralModel& m = model(study.model);
  c.participants = db.participants();
  c.tasks = db.tasks();
  std::map<std::string, const ParticipantRow*> by_id;
  for (const ParticipantRow& p : c.participants) {
    by_id[p.id] = &p;
    ++(p.simulated ? c.report.simulated : c.report.people);
  }
  std::map<std::pair<std::string, int>, const TaskRow*> task_of;
  for (const TaskRow& t : c.tasks) task_of[{t.participant_id, t.task_index}] = &t;

  std::unique_ptr<FeatureExtractor> extractor;
  if (options.features) extractor = make_feature_extractor(study.model, FeatureOptions{});
  std::map<std::pair<std::string, int>, std::vector<float>> features;
  auto feature_of = [&](const TaskRow& t) -> const std::vector<float>& {
    auto key = std::make_pair(t.participant_id, t.task_index);
    auto it = features.find(key);
    if (it == features.end())
      it = features.emplace(key, extractor->extract(m.generate(m.spec().denormalize(t.final_params)))).first;
    return it->second;
  };

  std::map<std::tuple<bool, std::string, int>, TaskStats> stats;
  std::map<std::tuple<bool, std::string, int>, std::vector<double>> minutes, params, feats;
  size_t done = 0;
  for (const TaskRow& t : c.tasks) {
    TaskOutcome outcome;
    outcome.row = &t;
    const auto p = by_id.find(t.participant_id);
    if (p == by_id.end())
      throw FormatError(
          fmt::format("study database {}: task of unknown participant {}", db.path(), t.participant_id));
    outcome.participant = p->second;
    const auto key = std::make_tuple(p->second->simulated, p->second->group_name, t.task_index);
    TaskStats& s = stats[key];
    s.group = p->second->group_name, s.simulated = p->second->simulated, s.task_index = t.task_index;
    s.kind = t.kind, s.interface = t.interface;
    if (t.ended_ms < 0) {
      ++s.unfinished;
      c.outcomes.push_back(outcome);
      continue;
    }
    minutes[key].push_back(t.minutes());
    if (t.kind == TaskKind::kReplicate && size_t(t.task_index) < study.tasks.size()) {
      const auto target = task_of.find({t.participant_id, study.tasks[size_t(t.task_index)].target});
      if (target != task_of.end() && target->second->ended_ms >= 0) {
        outcome.target = target->second;
        outcome.param_distance = rms(t.final_params, target->second->final_params);
        params[key].push_back(outcome.param_distance);
        if (extractor) {
          if (options.progress) options.progress(fmt::format("features {}/{}", ++done, c.tasks.size()));
          outcome.feature_distance = extractor->distance(feature_of(t), feature_of(*target->second));
          feats[key].push_back(outcome.feature_distance);
        }
      }
      if (t.satisfied >= 0) ++s.satisfied_asked, s.satisfied_yes += size_t(t.satisfied);
    }
    c.outcomes.push_back(outcome);
  }
  for (auto& [key, s] : stats) {
    s.minutes = stat(minutes[key]);
    s.param_distance = stat(params[key]);
    s.feature_distance = stat(feats[key]);
    c.report.tasks.push_back(s);
  }
  std::map<std::tuple<bool, std::string, std::string>, std::vector<double>> values;
  for (const Answer& a : db.answers()) {
    const auto p = by_id.find(a.participant_id);
    if (p == by_id.end()) continue;
    values[{p->second->simulated, a.item_id, a.interface}].push_back(a.value);
  }
  for (bool simulated : {false, true})
    for (const LikertItem& item : study.questionnaire.items) {
      std::vector<std::string> interfaces;
      if (item.per_interface)
        for (Interface i : study.interfaces) interfaces.push_back(to_string(i));
      else
        interfaces.push_back("");
      for (const std::string& i : interfaces) {
        const auto v = values.find({simulated, item.id, i});
        if (v != values.end()) c.report.items.push_back({item.id, i, simulated, stat(v->second)});
      }
    }
  return c;
}

std::string group_description(const Study& study, const std::string& name) {
  for (const Group& g : groups(study))
    if (g.name == name) {
      std::vector<std::string> parts;
      for (size_t t = 0; t < study.tasks.size(); ++t)
        parts.push_back(fmt::format("#{} {} with {}", t + 1, to_string(study.tasks[t].kind),
                                    to_string(task_interface(study, g, t))));
      return fmt::format("{}", fmt::join(parts, ", then "));
    }
  return "";
}

std::string markdown(const Computed& c) {
  const Report& r = c.report;
  std::ostringstream md;
  md << fmt::format("# Study report: {} ({})\n\n", r.study.name, r.study.model);
  if (r.simulated > 0)
    md << fmt::format(
        "> **{} of the {} participants are SIMULATED** (procspace study simulate, docs/STUDY.md): their rows "
        "measure the simulator's strategies and time model, not people. They are reported apart and are "
        "never "
        "user results.\n\n",
        r.simulated, r.simulated + r.people);
  for (bool simulated : {false, true}) {
    std::vector<const TaskStats*> rows;
    std::vector<std::string> names;
    for (const TaskStats& s : r.tasks)
      if (s.simulated == simulated) {
        rows.push_back(&s);
        if (std::find(names.begin(), names.end(), s.group) == names.end()) names.push_back(s.group);
      }
    if (rows.empty()) continue;
    md << fmt::format("## {} (Table 2 layout)\n\n", simulated ? "Simulated participants" : "Participants");
    for (const std::string& g : names)
      md << fmt::format("- Group {}: {}\n", g, group_description(r.study, g));
    md << "\n| |";
    for (const std::string& g : names) md << " Group " << g << " |";
    md << "\n|---|";
    for (size_t i = 0; i < names.size(); ++i) md << "---|";
    md << "\n";
    auto find = [&](const std::string& g, size_t t) -> const TaskStats* {
      for (const TaskStats* s : rows)
        if (s->group == g && size_t(s->task_index) == t) return s;
      return nullptr;
    };
    auto line = [&](const std::string& label, size_t t,
                    const std::function<std::string(const TaskStats&)>& cell) {
      md << "| " << label << " |";
      for (const std::string& g : names) {
        const TaskStats* s = find(g, t);
        md << " " << (s ? cell(*s) : "-") << " |";
      }
      md << "\n";
    };
    for (size_t t = 0; t < r.study.tasks.size(); ++t) {
      const bool replicate = r.study.tasks[t].kind == TaskKind::kReplicate;
      line(fmt::format("Time to {} #{} (min.)", replicate ? "replicate" : "design", t + 1), t,
           [](const TaskStats& s) { return mu_sigma(s.minutes); });
      if (!replicate) continue;
      line(fmt::format("Satisfied with replica #{} (%)", t + 1), t, [](const TaskStats& s) {
        return s.satisfied_asked ? fmt::format("{} ({} of {})", num(s.satisfied_percent(), 1),
                                               s.satisfied_yes, s.satisfied_asked)
                                 : std::string("-");
      });
      line(fmt::format("Replica #{} parameter distance (RMS)", t + 1), t,
           [](const TaskStats& s) { return mu_sigma(s.param_distance, 3); });
      line(fmt::format("Replica #{} feature distance (chi-square)", t + 1), t,
           [](const TaskStats& s) { return mu_sigma(s.feature_distance, 3); });
    }
    size_t unfinished = 0;
    for (const TaskStats* s : rows) unfinished += s->unfinished;
    if (unfinished)
      md << fmt::format("\n{} started tasks are unfinished and left out of the times.\n", unfinished);
    md << "\n";
    bool any = false;
    for (const ItemStats& i : r.items) any = any || i.simulated == simulated;
    if (!any) continue;
    md << fmt::format("Questionnaire (1: strongly disagree, {}: strongly agree; mean and sd):\n\n",
                      r.study.questionnaire.scale);
    md << "| item | interface | mean | sd | n |\n|---|---|---|---|---|\n";
    for (const ItemStats& i : r.items)
      if (i.simulated == simulated)
        md << fmt::format("| {} | {} | {} | {} | {} |\n", i.item_id, i.interface.empty() ? "-" : i.interface,
                          num(i.value.mean), sd_text(i.value), i.value.n);
    md << "\n";
  }
  md << "Times are ended - started of finished tasks; sd is the sample standard deviation (n - 1). Parameter "
        "distance: root mean square of the normalized parameter differences between a replica and its "
        "target; "
        "feature distance: FeatureExtractor::distance (sum of per-block chi-square distances) with the "
        "default "
        "feature options.\n";
  return md.str();
}

std::string task_category(const TaskStats& s) {
  return fmt::format("{} #{} {} ({})", s.group, s.task_index + 1, to_string(s.kind), short_name(s.interface));
}

std::string n_text(size_t lo, size_t hi) {
  return lo == hi ? fmt::format("n = {}", lo) : fmt::format("n = {}-{}", lo, hi);
}

bool has_bars(const train::Figure& f) {
  for (const train::Series& s : f.series)
    for (double v : s.y)
      if (std::isfinite(v)) return true;
  return false;
}

// Grouped bars over the (group, task) rows: one series per population, mean and one-sd error bar.
train::Figure task_bars(const Report& r, bool replicate_only,
                        const std::function<Stat(const TaskStats&)>& metric) {
  train::Figure f;
  f.x_label = "group, task, interface";
  for (const TaskStats& s : r.tasks)
    if ((!replicate_only || s.kind == TaskKind::kReplicate) &&
        std::find(f.categories.begin(), f.categories.end(), task_category(s)) == f.categories.end())
      f.categories.push_back(task_category(s));
  for (bool simulated : {false, true}) {
    train::Series series{"",
                         {},
                         std::vector<double>(f.categories.size(), kNaN),
                         train::palette(simulated ? 1 : 0),
                         std::vector<double>(f.categories.size(), kNaN)};
    size_t lo = SIZE_MAX, hi = 0;
    for (const TaskStats& s : r.tasks) {
      const auto k = std::find(f.categories.begin(), f.categories.end(), task_category(s));
      const Stat st = metric(s);
      if (s.simulated != simulated || k == f.categories.end() || st.n == 0) continue;
      const size_t i = size_t(k - f.categories.begin());
      series.y[i] = st.mean, series.error[i] = st.n > 1 ? st.sd : kNaN;
      lo = std::min(lo, st.n), hi = std::max(hi, st.n);
    }
    if (hi == 0) continue;
    series.label = fmt::format("{} ({})", population(simulated), n_text(lo, hi));
    f.series.push_back(std::move(series));
  }
  return f;
}

// Table 2's times (Group A: design with the sliders, then replicate with ours; Group B the other way).
void add_paper_times(train::Figure& f) {
  const std::map<std::string, std::pair<double, double>> paper{{"A design", {25, 5.8}},
                                                               {"A replicate", {4.1, 1.2}},
                                                               {"B design", {3.1, 0.9}},
                                                               {"B replicate", {37, 9.6}}};
  train::Series s{"paper, Table 2", {}, {}, {150, 150, 150}};
  bool any = false;
  for (const std::string& c : f.categories) {
    std::istringstream words(c);
    std::string group, task, kind;
    words >> group >> task >> kind;
    const auto p = paper.find(group + " " + kind);
    s.y.push_back(p == paper.end() ? kNaN : p->second.first);
    s.error.push_back(p == paper.end() ? kNaN : p->second.second);
    any = any || p != paper.end();
  }
  if (any) f.series.push_back(std::move(s));
}

// Figure 8: per questionnaire item a bar per interface (and population), mean and one-sd error bar.
train::Figure likert_figure(const Report& r) {
  train::Figure f;
  f.x_label = "item";
  f.title = fmt::format("Figure 8: questionnaire, 1 = disagree .. {} = agree", r.study.questionnaire.scale);
  f.y_label = "answer, mean ± 1 sd";
  f.height = 640;
  f.y_from_zero = true;
  for (const LikertItem& item : r.study.questionnaire.items)
    for (const ItemStats& i : r.items)
      if (i.item_id == item.id) {
        f.categories.push_back(item.id);
        break;
      }
  std::vector<std::tuple<bool, std::string>> keys;  // (simulated, interface) in order of appearance
  for (const ItemStats& i : r.items)
    if (std::find(keys.begin(), keys.end(), std::tuple{i.simulated, i.interface}) == keys.end())
      keys.emplace_back(i.simulated, i.interface);
  for (const auto& [simulated, interface] : keys) {
    const auto parsed = parse_interface(interface);
    train::Series s{"",
                    {},
                    std::vector<double>(f.categories.size(), kNaN),
                    parsed ? colour(*parsed) : Rgb{120, 120, 120},
                    std::vector<double>(f.categories.size(), kNaN)};
    if (simulated)
      s.color = {Rgb::value_type(s.color[0] / 2 + 100), Rgb::value_type(s.color[1] / 2 + 100),
                 Rgb::value_type(s.color[2] / 2 + 100)};
    size_t lo = SIZE_MAX, hi = 0;
    for (const ItemStats& i : r.items) {
      if (i.simulated != simulated || i.interface != interface) continue;
      const size_t k =
          size_t(std::find(f.categories.begin(), f.categories.end(), i.item_id) - f.categories.begin());
      s.y[k] = i.value.mean, s.error[k] = i.value.n > 1 ? i.value.sd : kNaN;
      lo = std::min(lo, i.value.n), hi = std::max(hi, i.value.n);
    }
    s.label = fmt::format("{}{} ({})", simulated && r.people > 0 ? "simulated, " : "",
                          interface.empty() ? "asked once" : interface, n_text(lo, hi));
    f.series.push_back(std::move(s));
  }
  f.references.push_back({double(r.study.questionnaire.scale), false, "top of the scale"});
  return f;
}

std::string html_report(const Computed& c, const std::vector<std::pair<std::string, std::string>>& figures) {
  const Report& r = c.report;
  std::string body;
  if (r.simulated > 0)
    body += fmt::format(
        "<p><b>{} of the {} participants are SIMULATED</b> (procspace study simulate): their rows "
        "measure the simulator, not people, and are reported apart.</p>\n",
        r.simulated, r.simulated + r.people);
  body += fmt::format("<p>Model {}; {} people, {} simulated participants; groups: ",
                      train::html_escape(r.study.model), r.people, r.simulated);
  for (const Group& g : groups(r.study))
    body += fmt::format("{}: {}. ", train::html_escape(g.name),
                        train::html_escape(group_description(r.study, g.name)));
  body += "</p>\n<h2>Tasks (Table 2)</h2>\n";
  std::vector<std::vector<std::string>> rows;
  for (const TaskStats& s : r.tasks)
    rows.push_back(
        {population(s.simulated), s.group, fmt::format("#{} {}", s.task_index + 1, to_string(s.kind)),
         to_string(s.interface), mu_sigma(s.minutes),
         s.satisfied_asked
             ? fmt::format("{} ({} of {})", num(s.satisfied_percent(), 1), s.satisfied_yes, s.satisfied_asked)
             : "-",
         mu_sigma(s.param_distance, 3), mu_sigma(s.feature_distance, 3), std::to_string(s.unfinished)});
  body += train::html_table({"population", "group", "task", "interface", "minutes", "satisfied (%)",
                             "parameter distance", "feature distance", "unfinished"},
                            rows);
  if (!r.items.empty()) {
    rows.clear();
    for (const ItemStats& i : r.items)
      rows.push_back({population(i.simulated), i.item_id, i.interface.empty() ? "-" : i.interface,
                      num(i.value.mean), sd_text(i.value), std::to_string(i.value.n)});
    body += "<h2>Questionnaire (Figure 8)</h2>\n" +
            train::html_table({"population", "item", "interface", "mean", "sd", "n"}, rows);
  }
  body += "<h2>Figures</h2>\n";
  for (const auto& [png, caption] : figures) body += train::html_figure(png, caption, png != "pairs.png");
  body += "<h2>Files</h2>\n<ul>\n";
  for (const char* file : {"summary.md", "summary.csv", "tasks.csv", "questionnaire.csv"})
    body += fmt::format("<li><a href=\"{0}\">{0}</a></li>\n", file);
  body += "</ul>\n";
  return train::html_page(fmt::format("Study report: {}", r.study.name), body);
}
}  // namespace

Stat stat(const std::vector<double>& values) {
  Stat s;
  s.n = values.size();
  if (s.n == 0) return s;
  for (double v : values) s.mean += v;
  s.mean /= double(s.n);
  if (s.n < 2) return s;
  double sum = 0.0;
  for (double v : values) sum += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(sum / double(s.n - 1));
  return s;
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char ch : text) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

Report compute_report(const StudyDb& db, const ReportOptions& options) {
  return compute(db, options).report;
}

Report write_report(const StudyDb& db, const std::string& dir, const ReportOptions& options) {
  const Computed c = compute(db, options);
  const Report& r = c.report;
  std::filesystem::create_directories(dir);
  const std::string base = dir + "/";

  std::string tasks =
      "participant,group,simulated,task,label,kind,interface,started_ms,ended_ms,minutes,timed_out,"
      "satisfied,param_distance,feature_distance\n";
  for (const TaskOutcome& o : c.outcomes) {
    const TaskRow& t = *o.row;
    tasks += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(t.participant_id),
                         csv_field(o.participant->group_name), int(o.participant->simulated), t.task_index,
                         csv_field(t.label), to_string(t.kind), to_string(t.interface), t.started_ms,
                         t.ended_ms < 0 ? "" : std::to_string(t.ended_ms),
                         t.ended_ms < 0 ? "" : fmt::format("{:.6f}", t.minutes()), int(t.timed_out),
                         t.satisfied < 0 ? "" : std::to_string(t.satisfied),
                         o.param_distance < 0 ? "" : fmt::format("{:.6f}", o.param_distance),
                         o.feature_distance < 0 ? "" : fmt::format("{:.6f}", o.feature_distance));
  }
  write_file_atomically(base + "tasks.csv", tasks);

  std::string summary = "population,group,task,kind,interface,metric,n,mean,sd\n";
  for (const TaskStats& s : r.tasks) {
    auto row = [&](const char* metric, const Stat& st) {
      summary +=
          fmt::format("{},{},{},{},{},{},{},{:.6f},{:.6f}\n", population(s.simulated), csv_field(s.group),
                      s.task_index, to_string(s.kind), to_string(s.interface), metric, st.n, st.mean, st.sd);
    };
    row("minutes", s.minutes);
    if (s.kind != TaskKind::kReplicate) continue;
    row("param_distance", s.param_distance);
    row("feature_distance", s.feature_distance);
    summary += fmt::format("{},{},{},{},{},satisfied_percent,{},{:.6f},\n", population(s.simulated),
                           csv_field(s.group), s.task_index, to_string(s.kind), to_string(s.interface),
                           s.satisfied_asked, s.satisfied_percent());
  }
  write_file_atomically(base + "summary.csv", summary);

  std::string questionnaire = "population,item,interface,n,mean,sd\n";
  for (const ItemStats& i : r.items)
    questionnaire += fmt::format("{},{},{},{},{:.6f},{:.6f}\n", population(i.simulated), csv_field(i.item_id),
                                 i.interface, i.value.n, i.value.mean, i.value.sd);
  write_file_atomically(base + "questionnaire.csv", questionnaire);
  write_file_atomically(base + "summary.md", markdown(c));

  // times.png (Table 2), likert.png (Figure 8), distances.png: bars with one-sd error bars, n in the legend.
  std::vector<std::pair<std::string, std::string>> figures;
  if (!r.tasks.empty()) {
    train::Figure f = task_bars(r, false, [](const TaskStats& s) { return s.minutes; });
    f.title = "Table 2: time per task", f.y_label = "time (min), mean ± 1 sd", f.height = 640;
    add_paper_times(f);
    train::write_figure(f, base + "times.png");
    figures.emplace_back("times.png", "Minutes to finish each task, per group (Table 2).");
    train::Figure d = task_bars(r, true, [](const TaskStats& s) { return s.param_distance; });
    d.title = "replica distance to its target", d.y_label = "parameter RMS (normalized)", d.height = 640;
    if (!d.categories.empty() && has_bars(d)) {
      train::write_figure(d, base + "distances.png");
      figures.emplace_back("distances.png",
                           "How far each replica is from the model it replicates (Figure 12).");
    }
  }
  if (!r.items.empty()) {
    train::write_figure(likert_figure(r), base + "likert.png");
    figures.emplace_back("likert.png", "Questionnaire answers per item and interface (Figure 8).");
  }
  // pairs.png (Figure 12): designed model | replica, a few per group.
  if (options.features) {
    const ProceduralModel& m = model(r.study.model);
    auto renderer = make_offscreen_renderer();
    std::vector<Image> tiles;
    std::vector<std::string> labels;
    std::map<std::string, int> drawn;
    const int size = options.pair_size;
    for (const TaskOutcome& o : c.outcomes) {
      if (!o.target) continue;
      const std::string group = (o.participant->simulated ? "sim " : "") + o.participant->group_name;
      if (drawn[group]++ >= options.pairs_per_group) continue;
      if (options.progress) options.progress(fmt::format("pairs: rendering {}", tiles.size() + 1));
      Image tile(2 * size, size, 3, 255);
      for (int side = 0; side < 2; ++side) {
        const TaskRow& t = side == 0 ? *o.target : *o.row;
        const Image shot = renderer->shaded(m.generate(m.spec().denormalize(t.final_params)),
                                            three_quarter_view(), size, size);
        for (int y = 0; y < size; ++y)
          for (int x = 0; x < size; ++x)
            for (int ch = 0; ch < 3; ++ch) tile.at(side * size + x, y, ch) = shot.at(x, y, ch);
      }
      tiles.push_back(std::move(tile));
      labels.push_back(fmt::format("{} {} rms {}", group, o.participant->id, num(o.param_distance, 3)));
    }
    if (!tiles.empty()) {
      write_png(compose_sheet(tiles, labels, std::min<int>(3, int(tiles.size()))), base + "pairs.png");
      figures.emplace_back("pairs.png", "Designed model (left) and its replica (right), a few per group.");
    }
  }
  write_file_atomically(base + "report.html", html_report(c, figures));
  return r;
}

size_t export_events_csv(const StudyDb& db, const std::string& path) {
  if (db.has_study()) check_rows(db, db.study());
  std::map<std::string, ParticipantRow> participants;
  for (const ParticipantRow& p : db.participants()) participants[p.id] = p;
  std::map<std::pair<std::string, int>, TaskRow> tasks;
  for (const TaskRow& t : db.tasks()) tasks[{t.participant_id, t.task_index}] = t;
  std::string out =
      "event_id,session_id,participant,group,simulated,task,kind,interface,seq,timestamp_ms,pane,action,"
      "latent,params\n";
  size_t rows = 0;
  for (const Event& e : db.events()) {
    const auto p = participants.find(e.participant_id);
    const auto t = tasks.find({e.participant_id, e.task_index});
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", e.id, csv_field(e.session_id),
        csv_field(e.participant_id), p == participants.end() ? "" : csv_field(p->second.group_name),
        p == participants.end() ? "" : std::to_string(int(p->second.simulated)),
        e.task_index < 0 ? "" : std::to_string(e.task_index),
        t == tasks.end() ? "" : to_string(t->second.kind),
        t == tasks.end() ? "" : to_string(t->second.interface), e.seq < 0 ? "" : std::to_string(e.seq),
        e.timestamp_ms, csv_field(e.pane), csv_field(e.action), csv_field(nlohmann::json(e.latent).dump()),
        csv_field(nlohmann::json(e.params).dump()));
    ++rows;
  }
  write_file_atomically(path, out);
  return rows;
}

}  // namespace procspace::study
