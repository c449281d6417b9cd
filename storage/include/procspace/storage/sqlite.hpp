// The one SQLite layer of ProcSpace (the landmark store, the study database), on SQLiteCpp: a file opened
// with SQLite's own reason when it fails, SQLite's errors as procspace errors naming the file, transactions,
// and typed column reads for loaders that validate every row.
#pragma once
#include <SQLiteCpp/SQLiteCpp.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <utility>

namespace procspace::storage {

// kReadOnly opens SQLITE_OPEN_READONLY: a reader never creates the file or writes to it.
enum class Access { kReadWrite, kReadOnly };

inline constexpr int kBusyTimeoutMs = 5000;  // how long a write waits for another writer's lock

// Throws the procspace error for e, its message prefixed with `what` (the file, as "study database a.db"):
// FormatError when the file is not an SQLite database or is damaged, IoError otherwise ("database is
// locked", "disk I/O error", "unable to open database file", ...).
[[noreturn]] void rethrow(const SQLite::Exception& e, const std::string& what);

class SqliteFile {
 public:
  // `what` names the file in every message. kReadWrite creates a missing file (tables are the caller's).
  // Throws IoError with SQLite's reason when the file cannot be opened.
  SqliteFile(const std::string& path, Access access, std::string what, int busy_timeout_ms = kBusyTimeoutMs);

  SQLite::Database& db() { return db_; }
  const SQLite::Database& db() const { return db_; }
  const std::string& what() const { return what_; }
  bool read_only() const { return read_only_; }

  // Runs fn and returns its result; an SQLite::Exception it throws becomes rethrow(e, what()).
  template <class Fn>
  decltype(auto) guard(Fn&& fn) const {
    try {
      return std::forward<Fn>(fn)();
    } catch (const SQLite::Exception& e) {
      rethrow(e, what_);
    }
  }
  // BEGIN IMMEDIATE, fn, COMMIT, guarded; ROLLBACK when fn throws, so a write is all or nothing.
  template <class Fn>
  void transaction(Fn&& fn) {
    guard([&] {
      SQLite::Transaction t(db_, SQLite::TransactionBehavior::IMMEDIATE);
      std::forward<Fn>(fn)();
      t.commit();
    });
  }
  void exec(const std::string& sql);  // guarded
  // Names of the tables, read before anything is written (garbage: FormatError).
  std::set<std::string> tables() const;
  std::set<std::string> columns(const std::string& table) const;  // PRAGMA table_info

 private:
  std::string what_;
  bool read_only_;
  SQLite::Database db_;
};

// Checked reads for row readers: a value of another SQLite type ('yesterday' in an INTEGER column, NULL
// where none is allowed) or outside [min, max] is a FormatError naming `row` and the column.
int64_t checked_int(const SQLite::Column& c, const std::string& row,
                    int64_t min = std::numeric_limits<int64_t>::min(),
                    int64_t max = std::numeric_limits<int64_t>::max());
std::optional<int64_t> checked_optional_int(const SQLite::Column& c, const std::string& row,
                                            int64_t min = std::numeric_limits<int64_t>::min(),
                                            int64_t max = std::numeric_limits<int64_t>::max());
std::string checked_text(const SQLite::Column& c, const std::string& row);
std::optional<std::string> checked_optional_text(const SQLite::Column& c, const std::string& row);

}  // namespace procspace::storage
