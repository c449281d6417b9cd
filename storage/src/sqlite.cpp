#include "procspace/storage/sqlite.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

#include "procspace/models/error.hpp"

namespace procspace::storage {
namespace {

int open_flags(Access access) {
  return access == Access::kReadOnly ? SQLite::OPEN_READONLY : SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE;
}

std::string shown(const SQLite::Column& c) {
  switch (c.getType()) {
    case SQLITE_NULL:
      return "NULL";
    case SQLITE_INTEGER:
      return std::to_string(c.getInt64());
    case SQLITE_FLOAT:
      return fmt::format("{}", c.getDouble());
    case SQLITE_TEXT:
      return fmt::format("'{}'", c.getText());
    default:
      return "a blob";
  }
}

}  // namespace

void rethrow(const SQLite::Exception& e, const std::string& what) {
  const int code = e.getErrorCode();
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
    throw FormatError(fmt::format("{}: {}", what, e.what()));
  throw IoError(fmt::format("{}: {}", what, e.what()));
}

SqliteFile::SqliteFile(const std::string& path, Access access, std::string what, int busy_timeout_ms)
    : what_(std::move(what)), read_only_(access == Access::kReadOnly), db_([&] {
        try {
          return SQLite::Database(path, open_flags(access), busy_timeout_ms);
        } catch (const SQLite::Exception& e) {
          throw IoError(fmt::format("{}: cannot open: {}", what_, e.what()));
        }
      }()) {}

void SqliteFile::exec(const std::string& sql) {
  guard([&] { db_.exec(sql); });
}

std::set<std::string> SqliteFile::tables() const {
  return guard([&] {
    std::set<std::string> names;
    SQLite::Statement q(db_, "SELECT name FROM sqlite_master WHERE type = 'table'");
    while (q.executeStep()) names.insert(q.getColumn(0).getString());
    return names;
  });
}

std::set<std::string> SqliteFile::columns(const std::string& table) const {
  return guard([&] {
    std::set<std::string> names;
    SQLite::Statement q(db_, fmt::format("PRAGMA table_info({})", table));
    while (q.executeStep()) names.insert(q.getColumn(1).getString());
    return names;
  });
}

int64_t checked_int(const SQLite::Column& c, const std::string& row, int64_t min, int64_t max) {
  if (c.getType() != SQLITE_INTEGER)
    throw FormatError(fmt::format("{}: {} is {}, not an integer", row, c.getName(), shown(c)));
  const int64_t v = c.getInt64();
  if (v < min || v > max)
    throw FormatError(fmt::format("{}: {} is {}, outside [{}, {}]", row, c.getName(), v, min, max));
  return v;
}

std::optional<int64_t> checked_optional_int(const SQLite::Column& c, const std::string& row, int64_t min,
                                            int64_t max) {
  if (c.isNull()) return std::nullopt;
  return checked_int(c, row, min, max);
}

std::string checked_text(const SQLite::Column& c, const std::string& row) {
  if (c.getType() != SQLITE_TEXT)
    throw FormatError(fmt::format("{}: {} is {}, not text", row, c.getName(), shown(c)));
  return c.getString();
}

std::optional<std::string> checked_optional_text(const SQLite::Column& c, const std::string& row) {
  if (c.isNull()) return std::nullopt;
  return checked_text(c, row);
}

}  // namespace procspace::storage
