#include "procspace/explorer/interaction_log.hpp"

#include "procspace/study/study_db.hpp"

namespace procspace::explorer {

InteractionLog::InteractionLog(const std::string& path, std::string session_id)
    : path_(path), session_id_(std::move(session_id)), db_(std::make_unique<study::StudyDb>(path)) {}

InteractionLog::~InteractionLog() = default;

void InteractionLog::set_study_context(const std::string& participant_id, int task_index) {
  participant_id_ = participant_id;
  task_index_ = task_index;
}

void InteractionLog::clear_study_context() {
  participant_id_.clear();
  task_index_ = -1;
}

void InteractionLog::record(const std::string& pane, const std::string& action,
                            const std::vector<float>& latent, const std::vector<double>& params) {
  study::Event e;
  e.session_id = session_id_;
  e.timestamp_ms = study::now_ms();
  e.pane = pane;
  e.action = action;
  e.latent = latent;
  e.params = params;
  e.participant_id = participant_id_;
  e.task_index = participant_id_.empty() ? -1 : task_index_;
  e.seq = participant_id_.empty() ? -1 : study::kNextSeq;
  db_->record(e);
}

std::vector<Interaction> InteractionLog::rows() const {
  std::vector<Interaction> out;
  for (study::Event& e : db_->events())
    out.push_back({std::move(e.session_id), e.timestamp_ms, std::move(e.pane), std::move(e.action),
                   std::move(e.latent), std::move(e.params), std::move(e.participant_id), e.task_index});
  return out;
}

std::string InteractionLog::new_session_id() {
  return study::random_id(16);
}

}  // namespace procspace::explorer
