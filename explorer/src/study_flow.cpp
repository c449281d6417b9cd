#include "procspace/explorer/study_flow.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace::explorer {

std::vector<Params> catalog_models(const study::Study& s) {
  const ProceduralModel& m = model(s.model);
  std::vector<Params> out;
  for (int i = 0; i < s.catalog_count; ++i) out.push_back(m.random(s.catalog_seed + uint64_t(i)));
  return out;
}

StudyFlow::StudyFlow(study::StudyDb& db, const study::Study& s, const std::string& participant_id)
    : db_(db), study_(s), groups_(study::groups(s)) {
  db_.bind(study_);
  if (participant_id.empty()) {
    // Counted and inserted in one claim: seats joining at once never take one group slot twice.
    participant_ = *db_.claim_participant(
        [&](const std::vector<study::ParticipantRow>& existing, study::ParticipantRow& row) {
          row.id = study::new_participant_id();
          row.group_index = int(study::assign_group(study::group_counts(existing, groups_.size())));
          row.group_name = groups_[size_t(row.group_index)].name;
          row.created_ms = study::now_ms();
          return true;
        });
    return;
  }
  const auto row = db_.participant(participant_id);
  if (!row)
    throw ValidationError(fmt::format("{}: no participant {} in this study", db_.path(), participant_id));
  if (row->finished_ms >= 0)
    throw ValidationError(fmt::format("{}: participant {} has already finished", db_.path(), participant_id));
  if (!db_.hold(participant_id))
    throw ValidationError(
        fmt::format("{}: participant {} is running on another seat", db_.path(), participant_id));
  if (row->group_index < 0 || size_t(row->group_index) >= groups_.size())
    throw ValidationError(fmt::format("{}: participant {} is in group {} of {}", db_.path(), participant_id,
                                      row->group_index, groups_.size()));
  participant_ = *row;
  resumed_ = true;
}

void StudyFlow::event(const std::string& action, const std::vector<double>& params) {
  study::Event e;
  e.session_id = participant_.id;
  e.timestamp_ms = study::now_ms();
  e.pane = "study";
  e.action = action;
  e.params = params;
  e.participant_id = participant_.id;
  e.task_index = step_ == FlowStep::kTask ? int(task_) : int(study_.tasks.size());
  e.seq = study::kNextSeq;
  db_.record(e);
}

void StudyFlow::enter_next_task() {
  task_ = study::resume_task(study_, db_, participant_.id);
  step_ = task_ < study_.tasks.size() ? FlowStep::kTask : FlowStep::kQuestionnaire;
}

void StudyFlow::next() {
  if (running_) throw Error("the task is running: press Done (finish_task) first");
  switch (step_) {
    case FlowStep::kInstructions:
      if (study_.catalog_count > 0 && !resumed_)
        step_ = FlowStep::kCatalog;
      else
        enter_next_task();
      return;
    case FlowStep::kCatalog:
      enter_next_task();
      return;
    case FlowStep::kTask:
      enter_next_task();
      return;
    case FlowStep::kQuestionnaire:
    case FlowStep::kFinished:
      return;
  }
}

std::string StudyFlow::task_label() const {
  return fmt::format("#{}", task_ + 1);
}

study::Interface StudyFlow::task_interface() const {
  return study::task_interface(study_, group(), task_);
}

std::vector<double> StudyFlow::target_params() const {
  const study::Task& t = task_definition();
  if (t.kind != study::TaskKind::kReplicate) return {};
  const auto target = db_.task(participant_.id, t.target);
  if (!target || target->ended_ms < 0)
    throw ValidationError(fmt::format("participant {}: task #{} replicates #{}, which is not finished",
                                      participant_.id, task_ + 1, t.target + 1));
  return target->final_params;
}

void StudyFlow::begin_task(int64_t now_ms) {
  if (step_ != FlowStep::kTask) throw Error("begin_task: no task is due");
  study::TaskRow row;
  row.participant_id = participant_.id;
  row.task_index = int(task_);
  row.kind = task_definition().kind;
  row.interface = task_interface();
  row.label = task_label();
  row.started_ms = now_ms;
  db_.start_task(row);
  started_ms_ = db_.task(participant_.id, int(task_))->started_ms;
  running_ = true;
  event(started_ms_ == now_ms ? "start " + task_label() : "resume " + task_label());
}

int64_t StudyFlow::remaining_ms(int64_t now_ms) const {
  const double limit = task_definition().time_limit_s;
  if (limit <= 0) return -1;
  return std::max<int64_t>(0, started_ms_ + int64_t(limit * 1000.0) - now_ms);
}

void StudyFlow::finish_task(int64_t now_ms, const std::vector<double>& final_params,
                            const std::vector<float>& latent, int satisfied, bool timed_out) {
  if (!running_) throw Error("finish_task: no task is running");
  const size_t dim = model(study_.model).spec().size();
  if (final_params.size() != dim)
    throw ValidationError(fmt::format("task {}: the final model has {} parameters, not {}", task_label(),
                                      final_params.size(), dim));
  for (size_t i = 0; i < dim; ++i)
    if (!(final_params[i] >= 0.0 && final_params[i] <= 1.0))
      throw ValidationError(
          fmt::format("task {}: final parameter {} = {} is outside [0,1]", task_label(), i, final_params[i]));
  const bool ask = task_definition().kind == study::TaskKind::kReplicate && task_definition().ask_satisfied;
  event(timed_out ? "time limit " + task_label() : "done " + task_label(), final_params);
  db_.end_task(participant_.id, int(task_), now_ms, final_params, latent, ask ? satisfied : -1, timed_out);
  running_ = false;
  enter_next_task();
}

std::vector<Question> StudyFlow::questions() const {
  std::vector<Question> out;
  std::vector<study::Interface> order;  // the interfaces in the order this participant used them
  for (size_t t = 0; t < study_.tasks.size(); ++t) {
    const study::Interface i = study::task_interface(study_, group(), t);
    if (std::find(order.begin(), order.end(), i) == order.end()) order.push_back(i);
  }
  for (const study::LikertItem& item : study_.questionnaire.items) {
    if (!item.per_interface) {
      out.push_back({item.id, item.text, "", ""});
      continue;
    }
    for (size_t k = 0; k < order.size(); ++k)
      out.push_back({item.id, item.text, study::to_string(order[k]), fmt::format("Application #{}", k + 1)});
  }
  return out;
}

void StudyFlow::submit(const std::vector<int>& values, int64_t now_ms) {
  if (step_ != FlowStep::kQuestionnaire) throw Error("submit: the questionnaire is not due");
  const std::vector<Question> qs = questions();
  if (values.size() != qs.size())
    throw ValidationError(
        fmt::format("questionnaire: {} answers for {} questions", values.size(), qs.size()));
  for (size_t i = 0; i < qs.size(); ++i)
    if (values[i] < 1 || values[i] > scale())
      throw ValidationError(fmt::format("questionnaire item \"{}\"{}: {} is outside [1, {}]", qs[i].item_id,
                                        qs[i].label.empty() ? "" : " (" + qs[i].label + ")", values[i],
                                        scale()));
  for (size_t i = 0; i < qs.size(); ++i)
    db_.answer({participant_.id, qs[i].item_id, qs[i].interface, values[i]});
  event("questionnaire submitted");
  db_.finish_participant(participant_.id, now_ms);
  step_ = FlowStep::kFinished;
}

}  // namespace procspace::explorer
