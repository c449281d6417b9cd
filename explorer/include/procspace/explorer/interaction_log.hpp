// The interaction log: one row per user action in the `interactions` table of a study database
// (procspace/study/study_db.hpp), so the explorer's log and a study are one file that `procspace study
// report / export` read. Rows carry the participant and task when a study flow set them. Each write is
// one transaction (WAL): a killed process loses nothing already logged.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace procspace::study {
class StudyDb;
}

namespace procspace::explorer {

struct Interaction {
  std::string session_id;
  int64_t timestamp_ms = 0;  // milliseconds since the Unix epoch
  std::string pane;    // "navigation", "interpolation", "gallery", "sliders", "positioning", "file", "study"
  std::string action;  // e.g. "move +x", "blend", "save", "undo"
  std::vector<float> latent;
  std::vector<double> params;  // normalized [0,1], spec order
  std::string participant_id;  // empty outside a study
  int task_index = -1;         // -1 outside a task
};

class InteractionLog {
 public:
  // Opens or creates the database (WAL); a log written before the study columns existed gains them.
  // Throws IoError naming the file and SQLite's message.
  InteractionLog(const std::string& path, std::string session_id);
  ~InteractionLog();
  InteractionLog(const InteractionLog&) = delete;
  InteractionLog& operator=(const InteractionLog&) = delete;

  const std::string& session_id() const { return session_id_; }
  const std::string& path() const { return path_; }
  // Rows recorded from now on belong to this participant's task (task_index -1: between tasks).
  void set_study_context(const std::string& participant_id, int task_index);
  void clear_study_context();
  // Inserts one row (this log's session id, the current time, the study context) in its own transaction.
  // Throws IoError.
  void record(const std::string& pane, const std::string& action, const std::vector<float>& latent,
              const std::vector<double>& params);
  // Every row in insertion order (all sessions). Throws IoError / FormatError.
  std::vector<Interaction> rows() const;

  // A fresh random session id: study::random_id(16).
  static std::string new_session_id();

 private:
  std::string path_;
  std::string session_id_;
  std::string participant_id_;
  int task_index_ = -1;
  std::unique_ptr<study::StudyDb> db_;
};

}  // namespace procspace::explorer
