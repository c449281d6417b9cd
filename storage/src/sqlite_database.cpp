// The SQLite engine (SQLiteCpp): a file opened with SQLite's own reason when it fails, SQLite's errors as
// procspace errors naming the file, BEGIN IMMEDIATE transactions.
#include <SQLiteCpp/SQLiteCpp.h>
#include <fmt/format.h>
#include <sqlite3.h>

#include <type_traits>

#include "engines.hpp"
#include "procspace/models/error.hpp"

namespace procspace::storage {
namespace {

// FormatError when the file is not an SQLite database or is damaged, IoError otherwise ("database is
// locked", "disk I/O error", ...), prefixed with `what`.
[[noreturn]] void rethrow(const SQLite::Exception& e, const std::string& what) {
  const int code = e.getErrorCode();
  if (code == SQLITE_NOTADB || code == SQLITE_CORRUPT)
    throw FormatError(fmt::format("{}: {}", what, e.what()));
  throw IoError(fmt::format("{}: {}", what, e.what()));
}

void bind_all(SQLite::Statement& s, const std::vector<Value>& params) {
  for (size_t i = 0; i < params.size(); ++i) {
    const int at = int(i) + 1;
    const Value& v = params[i];
    if (const auto* n = std::get_if<int64_t>(&v))
      s.bind(at, *n);
    else if (const auto* d = std::get_if<double>(&v))
      s.bind(at, *d);
    else if (const auto* t = std::get_if<std::string>(&v))
      s.bind(at, *t);
    else
      s.bind(at);  // NULL
  }
}

Value cell(const SQLite::Column& c) {
  switch (c.getType()) {
    case SQLITE_INTEGER:
      return c.getInt64();
    case SQLITE_FLOAT:
      return c.getDouble();
    case SQLITE_TEXT:
      return c.getString();
    case SQLITE_BLOB:
      return Blob{size_t(c.getBytes())};
    default:
      return std::monostate{};
  }
}

class SqliteDatabase final : public Database {
 public:
  SqliteDatabase(const std::string& path, Access access, std::string what, int busy_timeout_ms)
      : Database(Engine::kSqlite, std::move(what), access == Access::kReadOnly), db_([&] {
          try {
            return SQLite::Database(path,
                                    access == Access::kReadOnly
                                        ? SQLite::OPEN_READONLY
                                        : SQLite::OPEN_READWRITE | SQLite::OPEN_CREATE,
                                    busy_timeout_ms);
          } catch (const SQLite::Exception& e) {
            throw IoError(fmt::format("{}: cannot open: {}", this->what(), e.what()));
          }
        }()) {}

  Result query(const std::string& sql, const std::vector<Value>& params) const override {
    return guard([&] {
      SQLite::Statement s(db_, sql);
      bind_all(s, params);
      Result r;
      for (int c = 0; c < s.getColumnCount(); ++c) r.columns.emplace_back(s.getColumnName(c));
      while (s.executeStep()) {
        std::vector<Value>& row = r.rows.emplace_back();
        for (int c = 0; c < s.getColumnCount(); ++c) row.push_back(cell(s.getColumn(c)));
      }
      return r;
    });
  }

  int64_t execute(const std::string& sql, const std::vector<Value>& params) override {
    return guard([&] {
      SQLite::Statement s(db_, sql);
      bind_all(s, params);
      return int64_t(s.exec());
    });
  }

  void exec_script(const std::string& sql) override {
    guard([&] { db_.exec(sql); });
  }

  void transaction(const std::function<void()>& fn) override {
    if (in_transaction_) return fn();
    guard([&] {
      SQLite::Transaction t(db_, SQLite::TransactionBehavior::IMMEDIATE);
      in_transaction_ = true;
      try {
        fn();
      } catch (...) {
        in_transaction_ = false;
        throw;  // t rolls back
      }
      in_transaction_ = false;
      t.commit();
    });
  }

  void serialize(const std::string&) override {}  // BEGIN IMMEDIATE holds the file's write lock
  bool try_hold(const std::string&) override { return true; }
  void release(const std::string&) override {}

  std::set<std::string> tables() const override {
    std::set<std::string> names;
    for (const auto& row : query("SELECT name FROM sqlite_master WHERE type = 'table'", {}).rows)
      names.insert(std::get<std::string>(row[0]));
    return names;
  }

  std::set<std::string> columns(const std::string& table) const override {
    std::set<std::string> names;
    for (const auto& row : query(fmt::format("PRAGMA table_info({})", table), {}).rows)
      names.insert(std::get<std::string>(row[1]));
    return names;
  }

  const char* row_id() const override { return "rowid"; }

 private:
  template <class Fn>
  std::invoke_result_t<Fn> guard(Fn&& fn) const {
    try {
      return std::forward<Fn>(fn)();
    } catch (const SQLite::Exception& e) {
      rethrow(e, what());
    }
  }

  mutable SQLite::Database db_;
  bool in_transaction_ = false;
};

}  // namespace

std::unique_ptr<Database> open_sqlite(const std::string& path, Access access, std::string what,
                                      int busy_timeout_ms) {
  return std::make_unique<SqliteDatabase>(path, access, std::move(what), busy_timeout_ms);
}

}  // namespace procspace::storage
