#include "procspace/study/simulate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/design_map.hpp"
#include "procspace/sampling/kde/truncated_normal.hpp"
#include "procspace/train/bundle.hpp"
#include "procspace/train/latent_navigator.hpp"
#include "procspace/train/model_space.hpp"

namespace procspace::study {
namespace {

uint64_t splitmix(uint64_t a, uint64_t b) {
  uint64_t z = a + 0x9e3779b97f4a7c15ULL * (b + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double rms(const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]) * (a[i] - b[i]);
  return a.empty() ? 0.0 : std::sqrt(sum / double(a.size()));
}

std::vector<double> to_std(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// What every participant of one simulate_study call shares.
struct Context {
  const Study& study;
  const ProceduralModel& model;
  std::vector<Group> groups;
  std::shared_ptr<const train::ModelSpace> space;     // navigation
  std::shared_ptr<const kde::KernelDensity> density;  // map
  const SimulationOptions& options;
};

// One simulated participant's run: its clock, its random stream and the event writer.
class Participant {
 public:
  Participant(Context& context, StudyDb& db, const ParticipantRow& row, SimulationSummary& summary)
      : c_(context), db_(db), row_(row), summary_(summary), rng_(row.seed), clock_ms_(row.created_ms) {
    speed_ = std::exp(c_.options.time.speed_log_sd * kde::standard_normal(rng_));
  }

  void run() {
    const Group& group = c_.groups.at(size_t(row_.group_index));
    std::vector<std::vector<double>> finals(c_.study.tasks.size());
    std::vector<double> minutes(c_.study.interfaces.size(), 0.0),
        quality_sum(c_.study.interfaces.size(), 0.0);
    std::vector<int> uses(c_.study.interfaces.size(), 0);
    const ParamSpec& spec = c_.model.spec();
    for (size_t t = 0; t < c_.study.tasks.size(); ++t) {
      const Task& task = c_.study.tasks[t];
      const Interface interface = task_interface(c_.study, group, t);
      task_ = int(t);
      seq_ = 0;
      std::vector<double> target;
      if (task.kind == TaskKind::kReplicate) {
        target = finals.at(size_t(task.target));
      } else {  // the participant's taste: one of the catalog's models (or a random one)
        const uint64_t pick = uint64_t(kde::uniform01(rng_) * std::max(1, c_.study.catalog_count));
        target = spec.normalize(c_.model.random(c_.study.catalog_count > 0 ? c_.study.catalog_seed + pick
                                                                           : splitmix(row_.seed, 99)));
      }
      const int64_t started = clock_ms_;
      TaskRow start;
      start.participant_id = row_.id;
      start.task_index = int(t);
      start.kind = task.kind;
      start.interface = interface;
      start.label = fmt::format("#{}", t + 1);
      start.started_ms = started;
      db_.start_task(start);
      event("study", fmt::format("start {} #{}", to_string(task.kind), t + 1), {}, {});
      limit_ms_ = task.time_limit_s > 0 ? started + int64_t(task.time_limit_s * 1000.0) : -1;
      timed_out_ = false;
      latent_.clear();
      std::vector<double> final;
      if (interface == Interface::kNavigation)
        final = navigate(target);
      else if (interface == Interface::kSliders)
        final = sliders(target);
      else
        final = map(target);
      if (!timed_out_) wait(c_.options.time.done_median_s);
      const double perceived = look(final, target);
      const int satisfied = task.kind == TaskKind::kReplicate && task.ask_satisfied
                                ? int(perceived < c_.options.satisfied_rms)
                                : -1;
      event("study", timed_out_ ? "time limit" : "done", latent_, final);
      if (const auto stored = db_.task(row_.id, int(t)); stored && stored->ended_ms < 0)
        db_.end_task(row_.id, int(t), clock_ms_, final, latent_, satisfied, timed_out_);
      finals[t] = final;
      const size_t written =
          size_t(std::find(c_.study.interfaces.begin(), c_.study.interfaces.end(), interface) -
                 c_.study.interfaces.begin());
      minutes[written] += double(clock_ms_ - started) / 60000.0;
      quality_sum[written] += std::max(0.0, perceived);
      ++uses[written];
    }
    questionnaire(minutes, quality_sum, uses);
    db_.finish_participant(row_.id, clock_ms_);
  }

 private:
  // A made-up, documented rating rule (docs/STUDY.md): quicker and closer tasks rate an interface higher.
  void questionnaire(const std::vector<double>& minutes, const std::vector<double>& quality_sum,
                     const std::vector<int>& uses) {
    const int scale = c_.study.questionnaire.scale;
    task_ = int(c_.study.tasks.size());
    seq_ = 0;
    auto rate = [&](double ease, double quality) {
      const double r = 1.0 + (scale - 1) * (0.5 * ease + 0.5 * quality) + 0.5 * kde::standard_normal(rng_);
      return std::clamp(int(std::lround(r)), 1, scale);
    };
    double ease_all = 0.0, quality_all = 0.0;
    int used = 0;
    for (const LikertItem& item : c_.study.questionnaire.items) {
      if (!item.per_interface) continue;
      for (size_t i = 0; i < c_.study.interfaces.size(); ++i) {
        if (uses[i] == 0) continue;
        const double ease = 1.0 - std::min(1.0, minutes[i] / uses[i] / 30.0);
        const double quality = 1.0 - std::min(1.0, quality_sum[i] / uses[i] / 0.2);
        ease_all += ease, quality_all += quality, ++used;
        wait(c_.options.time.likert_median_s);
        const int value = rate(ease, quality);
        db_.answer({row_.id, item.id, to_string(c_.study.interfaces[i]), value});
        event("questionnaire", fmt::format("{} {} {}", item.id, to_string(c_.study.interfaces[i]), value), {},
              {});
      }
    }
    for (const LikertItem& item : c_.study.questionnaire.items) {
      if (item.per_interface) continue;
      wait(c_.options.time.likert_median_s);
      const int value = used ? rate(ease_all / used, quality_all / used) : (scale + 1) / 2;
      db_.answer({row_.id, item.id, "", value});
      event("questionnaire", fmt::format("{} {}", item.id, value), {}, {});
    }
  }

  double look(const std::vector<double>& a, const std::vector<double>& b) {
    return rms(a, b) + c_.options.perception_sd * kde::standard_normal(rng_);
  }
  void wait(double median_s) {
    const double s = median_s * speed_ * std::exp(c_.options.time.log_sd * kde::standard_normal(rng_));
    clock_ms_ += int64_t(std::lround(s * 1000.0));
  }
  bool out_of_time() {
    if (limit_ms_ >= 0 && clock_ms_ >= limit_ms_) timed_out_ = true;
    return timed_out_;
  }
  void event(const std::string& pane, const std::string& action, const std::vector<float>& latent,
             const std::vector<double>& params) {
    Event e;
    e.session_id = row_.id;
    e.timestamp_ms = clock_ms_;
    e.pane = pane;
    e.action = action;
    e.latent = latent;
    e.params = params;
    e.participant_id = row_.id;
    e.task_index = task_;
    e.seq = seq_++;
    if (db_.record(e)) {
      ++summary_.events_written;
      if (c_.options.on_event) c_.options.on_event(summary_.events_written);
    } else {
      ++summary_.events_already_there;
    }
  }

  // Greedy arrow steps: look at the six arrows' "next" and "last" models, click the one that looks closest
  // to the target; when none is closer, halve the step (down to 1/8 of the default); then press Done.
  std::vector<double> navigate(const std::vector<double>& target) {
    const train::ModelSpace& space = *c_.space;
    train::LatentNavigator navigator(space.box());  // at the box centre, the default step
    std::vector<double> current = space.decode_unit(navigator.current());
    double seen = look(current, target);
    for (int actions = 0; actions < c_.options.max_actions && seen > c_.options.good_enough_rms; ++actions) {
      if (out_of_time()) break;
      const Eigen::VectorXf z = navigator.current();
      double best = seen;
      Eigen::VectorXf best_z = z;
      std::string best_name;
      for (int axis = 0; axis < z.size(); ++axis)
        for (int dir : {1, -1})
          for (bool last : {false, true}) {  // each arrow shows its next and its last (box edge) model
            const train::Move move{axis, dir};
            const Eigen::VectorXf next = last ? navigator.last(move) : navigator.next(move);
            if (next[axis] == z[axis]) continue;
            const double d = look(space.decode_unit(next), target);
            if (d < best)
              best = d, best_z = next,
              best_name = fmt::format("{} {}{}", last ? "last" : "move", dir > 0 ? '+' : '-',
                                      "xyzw"[std::min(axis, 3)]);
          }
      if (best_name.empty()) {
        if (navigator.step() <= train::LatentNavigator::kDefaultStep / 8) break;
        navigator.set_step(navigator.step() / 2);
        wait(c_.options.time.step_median_s);
        latent_.assign(z.data(), z.data() + z.size());
        event("navigation", fmt::format("step {:g}", navigator.step()), latent_, current);
        continue;
      }
      wait(c_.options.time.arrow_median_s);
      navigator.set_current(best_z), seen = best, current = space.decode_unit(best_z);
      latent_.assign(best_z.data(), best_z.data() + best_z.size());
      event("navigation", best_name, latent_, current);
    }
    const Eigen::VectorXf& z = navigator.current();
    latent_.assign(z.data(), z.data() + z.size());
    return current;
  }

  // Coordinate search on the sliders from the defaults: one drag per slider sweeps it over [v - w, v + w],
  // the participant watches five positions and lets go at the one that looks closest to the target; each
  // pass over all sliders halves w (from 0.5 down to 1/32).
  std::vector<double> sliders(const std::vector<double>& target) {
    const ParamSpec& spec = c_.model.spec();
    std::vector<double> current = spec.normalize(spec.defaults());
    double seen = look(current, target);
    int actions = 0;
    for (double width = 0.5; width >= 1.0 / 32; width /= 2) {
      for (size_t k = 0; k < spec.size(); ++k) {
        if (seen <= c_.options.good_enough_rms || out_of_time() || actions >= c_.options.max_actions)
          return current;
        ++actions;
        wait(c_.options.time.slider_median_s);
        double best = seen, best_value = current[k];
        std::vector<double> tried = current;
        for (int j = 0; j < 5; ++j) {
          tried[k] = std::clamp(current[k] - width + j * width / 2, 0.0, 1.0);
          const double d = look(tried, target);
          if (d < best) best = d, best_value = tried[k];
        }
        current[k] = best_value, seen = best;
        event("sliders", fmt::format("slider {} {:.4f}", spec[k].name, current[k]), {}, current);
      }
    }
    return current;
  }

  // Map picks (Talton et al. 2009): at each zoom level click the icon that looks closest to the target,
  // centre there and zoom in 2x; stop after three zooms without a closer icon, or at zoom 256.
  std::vector<double> map(const std::vector<double>& target) {
    kde::MapOptions options;
    options.seed = splitmix(row_.seed, 7);
    kde::DesignMap design_map(c_.density, options);
    const kde::Viewport viewport;
    Eigen::Vector2d centre = design_map.project(c_.density->landmarks().colwise().mean().transpose());
    const ParamSpec& spec = c_.model.spec();
    std::vector<double> current = spec.normalize(spec.defaults());
    double seen = look(current, target);
    double zoom = 1.0;
    for (int fails = 0, actions = 0; fails < 3 && zoom <= 256.0 && actions < c_.options.max_actions;
         ++actions) {
      if (seen <= c_.options.good_enough_rms || out_of_time()) break;
      const std::vector<kde::MapIcon> icons = design_map.visible_icons(centre, zoom, viewport);
      wait(c_.options.time.map_median_s);
      double best = seen;
      const kde::MapIcon* pick = nullptr;
      for (const kde::MapIcon& icon : icons) {
        const double d = look(to_std(icon.params), target);
        if (d < best) best = d, pick = &icon;
      }
      if (pick) {
        current = to_std(pick->params), seen = best, centre = pick->position, fails = 0;
        event("map", fmt::format("pick icon {}", pick->landmark), {}, current);
      } else {
        ++fails;
      }
      zoom *= 2.0;
      event("map", fmt::format("zoom {:g}", zoom), {}, current);
    }
    return current;
  }

  Context& c_;
  StudyDb& db_;
  ParticipantRow row_;
  SimulationSummary& summary_;
  kde::Rng rng_;
  int64_t clock_ms_;
  double speed_ = 1.0;
  int task_ = 0;
  int64_t seq_ = 0;
  int64_t limit_ms_ = -1;
  bool timed_out_ = false;
  std::vector<float> latent_;
};

bool uses(const Study& study, Interface interface) {
  return std::find(study.interfaces.begin(), study.interfaces.end(), interface) != study.interfaces.end();
}

}  // namespace

SimulationSummary simulate_study(StudyDb& db, const Study& study, const std::string& bundle_dir,
                                 size_t participants, const SimulationOptions& options) {
  db.bind(study);
  Context context{study, model(study.model), groups(study), nullptr, nullptr, options};
  if (uses(study, Interface::kNavigation)) {
    context.space = std::make_shared<const train::ModelSpace>(
        train::read_bundle(bundle_dir, context.model.spec().hash()), bundle_dir);
    if (context.space->bundle().model != study.model)
      throw ValidationError(fmt::format("bundle {} is of model \"{}\", the study's model is \"{}\"",
                                        bundle_dir, context.space->bundle().model, study.model));
  }
  if (uses(study, Interface::kMap)) {
    std::vector<std::vector<double>> rows;
    for (const Preset& p : context.model.presets())
      rows.push_back(context.model.spec().normalize(context.model.preset(p.name)));
    const int catalog = study.catalog_count > 0 ? std::min(study.catalog_count, options.map_landmarks)
                                                : options.map_landmarks;
    for (int i = 0; i < catalog; ++i)
      rows.push_back(context.model.spec().normalize(context.model.random(study.catalog_seed + uint64_t(i))));
    Eigen::MatrixXd landmarks(rows.size(), context.model.spec().size());
    for (size_t r = 0; r < rows.size(); ++r)
      for (size_t c = 0; c < rows[r].size(); ++c) landmarks(Eigen::Index(r), Eigen::Index(c)) = rows[r][c];
    kde::KdeOptions kde_options;
    kde_options.diagonal = true;  // 2009 Appendix A's fast path for large d
    context.density = std::make_shared<const kde::KernelDensity>(landmarks, kde_options);
  }
  SimulationSummary summary;
  std::vector<ParticipantRow> simulated;
  for (const ParticipantRow& row : db.participants())
    if (row.simulated) simulated.push_back(row);
  const size_t total = std::max(participants, simulated.size());
  size_t index = 0;
  for (const ParticipantRow& row : simulated) {
    ++index;
    // Another process may run it (a seat of a PostgreSQL study); once held, it is unfinished or done.
    if (row.finished_ms >= 0 || !db.hold(row.id)) continue;
    const std::optional<ParticipantRow> now = db.participant(row.id);
    if (!now || now->finished_ms >= 0) continue;
    if (options.progress) options.progress(index, total);
    Participant(context, db, *now, summary).run();
    ++summary.participants_resumed;
  }
  const int64_t epoch = db.epoch_ms();
  // Participant i (0-based) is the same wherever it runs: its id, seed and clock come from i, its group
  // from the participants before it, and each i is claimed once however many processes add participants.
  const auto next = [&](const std::vector<ParticipantRow>& existing, ParticipantRow& row) {
    const size_t i = size_t(
        std::count_if(existing.begin(), existing.end(), [](const ParticipantRow& p) { return p.simulated; }));
    if (i >= participants) return false;
    row.id = fmt::format("sim-{:04d}", i + 1);
    row.group_index = int(assign_group(group_counts(existing, context.groups.size())));
    row.group_name = context.groups[size_t(row.group_index)].name;
    row.simulated = true;
    row.seed = splitmix(options.seed, i);
    row.created_ms = epoch + int64_t(i) * 3600 * 1000;  // one simulated participant an hour
    index = i + 1;
    return true;
  };
  while (const std::optional<ParticipantRow> row = db.claim_participant(next)) {
    if (options.progress) options.progress(index, total);
    Participant(context, db, *row, summary).run();
    ++summary.participants_added;
  }
  return summary;
}

}  // namespace procspace::study
