// The interaction log (SQLite): one row per user action, for user-study operators to export and analyse.
// Table `interactions(id, session_id, timestamp_ms, pane, action, latent, params)`; latent and params are
// JSON arrays (params normalized to [0,1], spec order). Each write is one transaction.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

struct sqlite3;

namespace procspace::explorer {

struct Interaction {
  std::string session_id;
  int64_t timestamp_ms = 0;  // milliseconds since the Unix epoch
  std::string pane;          // "navigation", "interpolation", "gallery", "sliders", "positioning", "file"
  std::string action;        // e.g. "move +x", "blend", "save", "undo"
  std::vector<float> latent;
  std::vector<double> params;
};

class InteractionLog {
 public:
  // Opens or creates the database (WAL journal). Throws IoError naming the file and SQLite's message.
  InteractionLog(const std::string& path, std::string session_id);
  ~InteractionLog();
  InteractionLog(const InteractionLog&) = delete;
  InteractionLog& operator=(const InteractionLog&) = delete;

  const std::string& session_id() const { return session_id_; }
  const std::string& path() const { return path_; }
  // Inserts one row (this log's session id, the current time) in its own transaction. Throws IoError.
  void record(const std::string& pane, const std::string& action, const std::vector<float>& latent,
              const std::vector<double>& params);
  // Every row in insertion order (all sessions). Throws IoError / FormatError.
  std::vector<Interaction> rows() const;

  // A fresh random session id (16 hex digits).
  static std::string new_session_id();

 private:
  void exec(const char* sql) const;
  std::string path_;
  std::string session_id_;
  sqlite3* db_ = nullptr;
};

}  // namespace procspace::explorer
