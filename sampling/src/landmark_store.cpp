#include "procspace/sampling/kde/landmark_store.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "procspace/models/error.hpp"

namespace procspace::kde {
namespace {

// A prepared statement that finalizes itself.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      throw IoError(fmt::format("landmark store: cannot prepare '{}': {}", sql, sqlite3_errmsg(db)));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void bind(int i, const std::string& v) {
    check(sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT));
  }
  void bind(int i, int64_t v) { check(sqlite3_bind_int64(stmt_, i, v)); }
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(fmt::format("landmark store: {}", sqlite3_errmsg(db_)));
  }
  std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }
  int64_t integer(int col) const { return sqlite3_column_int64(stmt_, col); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  void check(int rc) const {
    if (rc != SQLITE_OK) throw IoError(fmt::format("landmark store: bind failed: {}", sqlite3_errmsg(db_)));
  }
};

LandmarkSource parse_source(const std::string& s, int64_t id) {
  if (s == "preset") return LandmarkSource::kPreset;
  if (s == "user") return LandmarkSource::kUser;
  if (s == "transient") return LandmarkSource::kTransient;
  throw FormatError(fmt::format("landmark row {}: unknown source '{}'", id, s));
}

}  // namespace

const char* to_string(LandmarkSource source) {
  switch (source) {
    case LandmarkSource::kPreset:
      return "preset";
    case LandmarkSource::kUser:
      return "user";
    case LandmarkSource::kTransient:
      return "transient";
  }
  return "user";
}

LandmarkStore::LandmarkStore(const std::string& path, StoreAccess access) : path_(path) {
  const bool read_only = access == StoreAccess::kReadOnly;
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw IoError(fmt::format("landmark store '{}': cannot open: {}", path, msg));
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    // Looked at before anything is written: only a new, empty file gets the tables.
    std::set<std::string> tables;
    {
      Statement q(db_, "SELECT name FROM sqlite_master WHERE type = 'table'");
      while (q.step()) tables.insert(q.text(0));
    }
    if (tables.empty() && !read_only) {
      // Rollback journal with full sync: a committed transaction survives a crash, an open one is undone.
      exec("PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
      exec(
          "BEGIN IMMEDIATE;"
          "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
          "CREATE TABLE IF NOT EXISTS landmarks (id INTEGER PRIMARY KEY AUTOINCREMENT, model TEXT NOT NULL,"
          " spec_hash TEXT NOT NULL, params TEXT NOT NULL, source TEXT NOT NULL, name TEXT NOT NULL DEFAULT "
          "'', created_unix INTEGER NOT NULL);"
          "CREATE INDEX IF NOT EXISTS landmarks_by_model ON landmarks (model);"
          "INSERT OR IGNORE INTO meta (key, value) VALUES ('format', 'procspace-landmarks');"
          "INSERT OR IGNORE INTO meta (key, value) VALUES ('version', '1');"
          "COMMIT;");
      tables = {"meta", "landmarks"};
    }
    if (!tables.contains("meta") || !tables.contains("landmarks"))
      throw FormatError(
          fmt::format("landmark store '{}': not a landmark database (it holds tables: {})", path,
                      tables.empty() ? std::string("none") : fmt::format("{}", fmt::join(tables, ", "))));
    Statement q(db_, "SELECT key, value FROM meta WHERE key IN ('format', 'version') ORDER BY key");
    std::string format, version;
    while (q.step()) (q.text(0) == "format" ? format : version) = q.text(1);
    if (format != "procspace-landmarks" || version != std::to_string(kLandmarkStoreVersion))
      throw FormatError(
          fmt::format("landmark store '{}': format '{}' version '{}', expected procspace-landmarks {}", path,
                      format, version, kLandmarkStoreVersion));
    if (!read_only) exec("PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
  } catch (const IoError& e) {
    sqlite3_close(db_);
    throw FormatError(fmt::format("landmark store '{}': not a landmark database ({})", path, e.what()));
  } catch (...) {
    sqlite3_close(db_);
    throw;
  }
}

LandmarkStore::~LandmarkStore() {
  sqlite3_close(db_);
}

void LandmarkStore::exec(const std::string& sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    throw IoError(fmt::format("landmark store '{}': {}", path_, msg));
  }
}

int64_t LandmarkStore::insert(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                              const std::string& name) {
  model.spec().validate(raw);
  const auto now =
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch())
          .count();
  Statement s(
      db_,
      "INSERT INTO landmarks (model, spec_hash, params, source, name, created_unix) VALUES (?,?,?,?,?,?)");
  s.bind(1, model.name());
  s.bind(2, model.spec().hash());
  s.bind(3, nlohmann::json(raw).dump(-1, ' ', false, nlohmann::json::error_handler_t::strict));
  s.bind(4, std::string(to_string(source)));
  s.bind(5, name);
  s.bind(6, static_cast<int64_t>(now));
  s.step();
  return sqlite3_last_insert_rowid(db_);
}

int64_t LandmarkStore::add(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                           const std::string& name) {
  exec("BEGIN IMMEDIATE;");
  int64_t id = 0;
  try {
    id = insert(model, raw, source, name);
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    throw;
  }
  exec("COMMIT;");
  return id;
}

std::vector<int64_t> LandmarkStore::add_all(const ProceduralModel& model, const std::vector<Params>& raws,
                                            LandmarkSource source) {
  exec("BEGIN IMMEDIATE;");
  std::vector<int64_t> ids;
  try {
    for (const Params& raw : raws) ids.push_back(insert(model, raw, source, ""));
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    throw;
  }
  exec("COMMIT;");
  return ids;
}

size_t LandmarkStore::seed_presets(const ProceduralModel& model) {
  exec("BEGIN IMMEDIATE;");
  size_t added = 0;
  try {
    for (const Preset& preset : model.presets()) {
      Statement q(db_,
                  "SELECT COUNT(*) FROM landmarks WHERE model = ? AND spec_hash = ? AND source = 'preset' "
                  "AND name = ?");
      q.bind(1, model.name());
      q.bind(2, model.spec().hash());
      q.bind(3, preset.name);
      q.step();
      if (q.integer(0) > 0) continue;
      insert(model, model.spec().from_map(preset.values), LandmarkSource::kPreset, preset.name);
      ++added;
    }
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK;", nullptr, nullptr, nullptr);
    throw;
  }
  exec("COMMIT;");
  return added;
}

std::vector<StoredLandmark> LandmarkStore::list(const ProceduralModel& model) const {
  Statement q(
      db_,
      "SELECT id, model, spec_hash, params, source, name, created_unix FROM landmarks WHERE model = ? "
      "ORDER BY id");
  q.bind(1, model.name());
  std::vector<StoredLandmark> out;
  const std::string hash = model.spec().hash();
  while (q.step()) {
    StoredLandmark l;
    l.id = q.integer(0);
    l.model = q.text(1);
    l.spec_hash = q.text(2);
    if (l.spec_hash != hash)
      throw FormatError(
          fmt::format("landmark row {} (model '{}'): spec hash {} does not match the model's {}", l.id,
                      l.model, l.spec_hash, hash));
    const std::string params = q.text(3);
    const nlohmann::json j = nlohmann::json::parse(params, nullptr, false);
    if (j.is_discarded() || !j.is_array())
      throw FormatError(
          fmt::format("landmark row {} (model '{}'): params are not a JSON array", l.id, l.model));
    if (j.size() != model.spec().size())
      throw FormatError(fmt::format("landmark row {} (model '{}'): {} parameters, the spec has {}", l.id,
                                    l.model, j.size(), model.spec().size()));
    for (size_t s = 0; s < j.size(); ++s) {
      if (!j[s].is_number() || !std::isfinite(j[s].get<double>()))
        throw FormatError(
            fmt::format("landmark row {} (model '{}'): parameter '{}' is {}, not a finite number", l.id,
                        l.model, model.spec()[s].name, j[s].dump()));
      l.raw.push_back(j[s].get<double>());
    }
    try {
      model.spec().validate(l.raw);
    } catch (const ParamError& e) {
      throw ParamError(fmt::format("landmark row {} (model '{}'): {}", l.id, l.model, e.what()));
    }
    l.source = parse_source(q.text(4), l.id);
    l.name = q.text(5);
    l.created_unix = q.integer(6);
    out.push_back(std::move(l));
  }
  return out;
}

Eigen::MatrixXd LandmarkStore::normalized(const ProceduralModel& model) const {
  const std::vector<StoredLandmark> rows = list(model);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(model.spec().size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::vector<double> unit = model.spec().normalize(rows[i].raw);
    for (size_t s = 0; s < unit.size(); ++s)
      x(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(s)) = unit[s];
  }
  return x;
}

void LandmarkStore::remove(int64_t id) {
  Statement s(db_, "DELETE FROM landmarks WHERE id = ?");
  s.bind(1, id);
  s.step();
  if (sqlite3_changes(db_) == 0) throw ParamError(fmt::format("landmark store: no landmark with id {}", id));
}

size_t LandmarkStore::count(const std::string& model) const {
  Statement q(db_, "SELECT COUNT(*) FROM landmarks WHERE model = ?");
  q.bind(1, model);
  q.step();
  return static_cast<size_t>(q.integer(0));
}

}  // namespace procspace::kde
