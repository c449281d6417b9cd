// The one store interface of ProcSpace (the landmark store, the study database) over two engines, chosen by
// the location: an SQLite file (the default, embedded) or a PostgreSQL server (`postgresql://...`, many
// seats at once). SQL is written once with `?` placeholders; engine errors become procspace errors naming
// the store; every write runs in one transaction.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace procspace::storage {

// kReadOnly: a reader never creates the store or writes to it (SQLite: SQLITE_OPEN_READONLY; PostgreSQL:
// default_transaction_read_only).
enum class Access { kReadWrite, kReadOnly };
enum class Engine { kSqlite, kPostgres };

inline constexpr int kBusyTimeoutMs = 5000;  // how long an SQLite write waits for another writer's lock

struct Blob {
  size_t bytes = 0;
};
// A cell or a parameter: NULL, an integer, a real, text (SQLite may also hold a blob, never written here).
using Value = std::variant<std::monostate, int64_t, double, std::string, Blob>;

// One cell of a result, with its column's name for messages.
struct Field {
  std::string_view column;
  const Value& value;
  bool is_null() const { return std::holds_alternative<std::monostate>(value); }
};

struct Result {
  std::vector<std::string> columns;
  std::vector<std::vector<Value>> rows;
  size_t size() const { return rows.size(); }
  bool empty() const { return rows.empty(); }
  Field at(size_t row, size_t column) const { return {columns.at(column), rows.at(row).at(column)}; }
};

// True for a PostgreSQL connection URI (postgresql://... or postgres://...), false for a file path.
bool is_postgres_uri(const std::string& location);
// The location with any password in it replaced by "***", for messages.
std::string redacted(const std::string& location);

class Database {
 public:
  virtual ~Database() = default;
  Engine engine() const { return engine_; }
  const std::string& what() const { return what_; }  // names the store in every message
  bool read_only() const { return read_only_; }

  // Every method throws IoError naming what() for an engine failure (SQLite "database is locked", a lost
  // server connection: the next call connects again) and FormatError for a damaged SQLite file.
  // One statement; `?` placeholders bound in order. Inside transaction() it runs in that transaction.
  virtual Result query(const std::string& sql, const std::vector<Value>& params = {}) const = 0;
  // Like query; returns the number of rows changed.
  virtual int64_t execute(const std::string& sql, const std::vector<Value>& params = {}) = 0;
  // Several statements without parameters (a schema).
  virtual void exec_script(const std::string& sql) = 0;
  // Runs fn in one transaction: committed when fn returns, rolled back when it throws (rethrown). SQLite
  // takes the write lock first (BEGIN IMMEDIATE); PostgreSQL runs READ COMMITTED.
  virtual void transaction(const std::function<void()>& fn) = 0;
  // Inside transaction(): waits until no other open transaction has taken `key`, so read-then-write steps
  // of one key run one at a time (PostgreSQL: an advisory lock; SQLite holds the write lock already).
  virtual void serialize(const std::string& key) = 0;
  // Holds `key` for this connection until release() or the process ends (a killed process lets go); false
  // when another connection holds it. PostgreSQL: a session advisory lock, taken again after a reconnect.
  // SQLite: always true (one process writes a study file at a time).
  virtual bool try_hold(const std::string& key) = 0;
  virtual void release(const std::string& key) = 0;
  virtual std::set<std::string> tables() const = 0;  // before anything is written
  virtual std::set<std::string> columns(const std::string& table) const = 0;
  // The expression that names a row's place in messages: SQLite "rowid", PostgreSQL "ctid".
  virtual const char* row_id() const = 0;

 protected:
  Database(Engine engine, std::string what, bool read_only)
      : engine_(engine), what_(std::move(what)), read_only_(read_only) {}

 private:
  Engine engine_;
  std::string what_;
  bool read_only_;
};

// Opens the store at `location`: a postgresql:// URI connects to that server (IoError with the server's
// reason when it cannot), anything else is an SQLite file (kReadWrite creates a missing file; tables are
// the caller's). `what` prefixes every message, e.g. "study database a.db".
std::unique_ptr<Database> open_database(const std::string& location, Access access, std::string what,
                                        int busy_timeout_ms = kBusyTimeoutMs);

// The DDL for `engine`, written once for SQLite: PostgreSQL gets BIGINT for INTEGER, DOUBLE PRECISION for
// REAL and an identity column for INTEGER PRIMARY KEY AUTOINCREMENT (docs/FORMATS.md).
std::string schema(Engine engine, const std::string& sqlite_ddl);

// Checked reads for row readers: a value of another type ('yesterday' in an INTEGER column, NULL where
// none is allowed) or outside [min, max] is a FormatError naming `row` and the column.
int64_t checked_int(const Field& f, const std::string& row, int64_t min = std::numeric_limits<int64_t>::min(),
                    int64_t max = std::numeric_limits<int64_t>::max());
std::optional<int64_t> checked_optional_int(const Field& f, const std::string& row,
                                            int64_t min = std::numeric_limits<int64_t>::min(),
                                            int64_t max = std::numeric_limits<int64_t>::max());
// An integer or a real, as a double.
double checked_real(const Field& f, const std::string& row);
std::string checked_text(const Field& f, const std::string& row);
std::optional<std::string> checked_optional_text(const Field& f, const std::string& row);

}  // namespace procspace::storage
