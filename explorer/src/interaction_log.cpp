#include "procspace/explorer/interaction_log.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <random>

#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

// Finalizes a prepared statement on every path out of a scope.
struct Statement {
  sqlite3_stmt* stmt = nullptr;
  ~Statement() { sqlite3_finalize(stmt); }
};

}  // namespace

InteractionLog::InteractionLog(const std::string& path, std::string session_id)
    : path_(path), session_id_(std::move(session_id)) {
  if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw IoError(fmt::format("interaction log {}: cannot open ({})", path, message));
  }
  sqlite3_busy_timeout(db_, 2000);
  try {
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=NORMAL");
    exec(
        "CREATE TABLE IF NOT EXISTS interactions (id INTEGER PRIMARY KEY AUTOINCREMENT, session_id TEXT NOT "
        "NULL, "
        "timestamp_ms INTEGER NOT NULL, pane TEXT NOT NULL, action TEXT NOT NULL, latent TEXT NOT NULL, "
        "params TEXT NOT NULL)");
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

InteractionLog::~InteractionLog() {
  sqlite3_close(db_);
}

void InteractionLog::exec(const char* sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    throw IoError(fmt::format("interaction log {}: {} ({})", path_, message, sql));
  }
}

void InteractionLog::record(const std::string& pane, const std::string& action,
                            const std::vector<float>& latent, const std::vector<double>& params) {
  const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  const std::string latent_json = nlohmann::json(latent).dump();
  const std::string params_json = nlohmann::json(params).dump();
  exec("BEGIN IMMEDIATE");
  try {
    Statement s;
    const char* sql =
        "INSERT INTO interactions (session_id, timestamp_ms, pane, action, latent, params) VALUES (?, ?, ?, "
        "?, ?, ?)";
    if (sqlite3_prepare_v2(db_, sql, -1, &s.stmt, nullptr) != SQLITE_OK)
      throw IoError(fmt::format("interaction log {}: {}", path_, sqlite3_errmsg(db_)));
    sqlite3_bind_text(s.stmt, 1, session_id_.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_int64(s.stmt, 2, now);
    sqlite3_bind_text(s.stmt, 3, pane.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s.stmt, 4, action.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s.stmt, 5, latent_json.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(s.stmt, 6, params_json.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(s.stmt) != SQLITE_DONE)
      throw IoError(fmt::format("interaction log {}: insert failed ({})", path_, sqlite3_errmsg(db_)));
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<Interaction> InteractionLog::rows() const {
  Statement s;
  const char* sql =
      "SELECT session_id, timestamp_ms, pane, action, latent, params FROM interactions ORDER BY id";
  if (sqlite3_prepare_v2(db_, sql, -1, &s.stmt, nullptr) != SQLITE_OK)
    throw IoError(fmt::format("interaction log {}: {}", path_, sqlite3_errmsg(db_)));
  std::vector<Interaction> out;
  int rc;
  auto text = [&](int column) {
    const unsigned char* t = sqlite3_column_text(s.stmt, column);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  };
  while ((rc = sqlite3_step(s.stmt)) == SQLITE_ROW) {
    Interaction row;
    row.session_id = text(0);
    row.timestamp_ms = sqlite3_column_int64(s.stmt, 1);
    row.pane = text(2);
    row.action = text(3);
    try {
      row.latent = nlohmann::json::parse(text(4)).get<std::vector<float>>();
      row.params = nlohmann::json::parse(text(5)).get<std::vector<double>>();
    } catch (const nlohmann::json::exception& e) {
      throw FormatError(
          fmt::format("interaction log {}: a row's latent/params is not a JSON array ({})", path_, e.what()));
    }
    out.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE) throw IoError(fmt::format("interaction log {}: {}", path_, sqlite3_errmsg(db_)));
  return out;
}

std::string InteractionLog::new_session_id() {
  std::random_device device;
  std::mt19937_64 rng((uint64_t(device()) << 32) ^ device() ^
                      uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()));
  return fmt::format("{:016x}", rng());
}

}  // namespace procspace::explorer
