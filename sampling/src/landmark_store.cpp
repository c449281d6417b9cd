#include "procspace/sampling/kde/landmark_store.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "procspace/models/error.hpp"
#include "procspace/storage/sqlite.hpp"

namespace procspace::kde {
namespace {

// The semantic layout (2009 §4.1), added after version 1: writers create it when missing, readers do not.
constexpr const char* kLayoutTable =
    "CREATE TABLE IF NOT EXISTS layout (landmark_id INTEGER PRIMARY KEY, x REAL NOT NULL, y REAL NOT NULL,"
    " moved_unix INTEGER NOT NULL);";

int64_t now_unix() {
  return std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

LandmarkSource parse_source(const std::string& s, int64_t id) {
  if (s == "preset") return LandmarkSource::kPreset;
  if (s == "user") return LandmarkSource::kUser;
  throw FormatError(fmt::format("landmark row {}: unknown source '{}'", id, s));
}

}  // namespace

const char* to_string(LandmarkSource source) {
  switch (source) {
    case LandmarkSource::kPreset:
      return "preset";
    case LandmarkSource::kUser:
      return "user";
  }
  return "user";
}

LandmarkStore::LandmarkStore(const std::string& path, StoreAccess access)
    : file_(std::make_unique<storage::SqliteFile>(
          path, access == StoreAccess::kReadOnly ? storage::Access::kReadOnly : storage::Access::kReadWrite,
          fmt::format("landmark store '{}'", path))) {
  // Looked at before anything is written: only a new, empty file gets the tables.
  std::set<std::string> tables = file_->tables();
  // Rollback journal with full sync: a committed transaction survives a crash, an open one is undone.
  constexpr const char* kJournal = "PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;";
  if (tables.empty() && !file_->read_only()) {
    file_->exec(kJournal);
    file_->transaction([&] {
      file_->db().exec(
          "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
          "CREATE TABLE IF NOT EXISTS landmarks (id INTEGER PRIMARY KEY AUTOINCREMENT, model TEXT NOT NULL,"
          " spec_hash TEXT NOT NULL, params TEXT NOT NULL, source TEXT NOT NULL, name TEXT NOT NULL DEFAULT "
          "'', created_unix INTEGER NOT NULL);"
          "CREATE INDEX IF NOT EXISTS landmarks_by_model ON landmarks (model);"
          "INSERT OR IGNORE INTO meta (key, value) VALUES ('format', 'procspace-landmarks');"
          "INSERT OR IGNORE INTO meta (key, value) VALUES ('version', '1');");
    });
    tables = {"meta", "landmarks"};
  }
  if (!tables.contains("meta") || !tables.contains("landmarks"))
    throw FormatError(
        fmt::format("{}: not a landmark database (it holds tables: {})", file_->what(),
                    tables.empty() ? std::string("none") : fmt::format("{}", fmt::join(tables, ", "))));
  std::string format, version;
  file_->guard([&] {
    SQLite::Statement q(file_->db(),
                        "SELECT key, value FROM meta WHERE key IN ('format', 'version') ORDER BY key");
    while (q.executeStep())
      (q.getColumn(0).getString() == "format" ? format : version) = q.getColumn(1).getString();
  });
  if (format != "procspace-landmarks" || version != std::to_string(kLandmarkStoreVersion))
    throw FormatError(fmt::format("{}: format '{}' version '{}', expected procspace-landmarks {}",
                                  file_->what(), format, version, kLandmarkStoreVersion));
  if (!file_->read_only()) {
    file_->exec(kJournal);
    if (!tables.contains("layout")) file_->transaction([&] { file_->db().exec(kLayoutTable); });
  }
}

LandmarkStore::~LandmarkStore() = default;

int64_t LandmarkStore::insert(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                              const std::string& name) {
  model.spec().validate(raw);
  const int64_t now = now_unix();
  SQLite::Statement s(
      file_->db(),
      "INSERT INTO landmarks (model, spec_hash, params, source, name, created_unix) VALUES (?,?,?,?,?,?)");
  s.bind(1, model.name());
  s.bind(2, model.spec().hash());
  s.bind(3, nlohmann::json(raw).dump(-1, ' ', false, nlohmann::json::error_handler_t::strict));
  s.bind(4, to_string(source));
  s.bind(5, name);
  s.bind(6, static_cast<int64_t>(now));
  s.exec();
  return file_->db().getLastInsertRowid();
}

int64_t LandmarkStore::add(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                           const std::string& name) {
  int64_t id = 0;
  file_->transaction([&] { id = insert(model, raw, source, name); });
  return id;
}

std::vector<int64_t> LandmarkStore::add_all(const ProceduralModel& model, const std::vector<Params>& raws,
                                            LandmarkSource source) {
  std::vector<int64_t> ids;
  file_->transaction([&] {
    for (const Params& raw : raws) ids.push_back(insert(model, raw, source, ""));
  });
  return ids;
}

size_t LandmarkStore::seed_presets(const ProceduralModel& model) {
  size_t added = 0;
  file_->transaction([&] {
    for (const Preset& preset : model.presets()) {
      SQLite::Statement q(file_->db(),
                          "SELECT COUNT(*) FROM landmarks WHERE model = ? AND spec_hash = ? AND source = "
                          "'preset' AND name = ?");
      q.bind(1, model.name());
      q.bind(2, model.spec().hash());
      q.bind(3, preset.name);
      q.executeStep();
      if (q.getColumn(0).getInt64() > 0) continue;
      insert(model, model.spec().from_map(preset.values), LandmarkSource::kPreset, preset.name);
      ++added;
    }
  });
  return added;
}

std::vector<StoredLandmark> LandmarkStore::list(const ProceduralModel& model) const {
  return file_->guard([&] {
    SQLite::Statement q(
        file_->db(),
        "SELECT id, model, spec_hash, params, source, name, created_unix FROM landmarks WHERE model = ? "
        "ORDER BY id");
    q.bind(1, model.name());
    std::vector<StoredLandmark> out;
    const std::string hash = model.spec().hash();
    while (q.executeStep()) {
      StoredLandmark l;
      l.id = q.getColumn(0).getInt64();
      l.model = q.getColumn(1).getString();
      l.spec_hash = q.getColumn(2).getString();
      if (l.spec_hash != hash)
        throw FormatError(
            fmt::format("landmark row {} (model '{}'): spec hash {} does not match the model's {}", l.id,
                        l.model, l.spec_hash, hash));
      const nlohmann::json j = nlohmann::json::parse(q.getColumn(3).getString(), nullptr, false);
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
      l.source = parse_source(q.getColumn(4).getString(), l.id);
      l.name = q.getColumn(5).getString();
      l.created_unix = q.getColumn(6).getInt64();
      out.push_back(std::move(l));
    }
    return out;
  });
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
  int removed = 0;
  file_->transaction([&] {
    SQLite::Statement s(file_->db(), "DELETE FROM landmarks WHERE id = ?");
    s.bind(1, id);
    removed = s.exec();
    SQLite::Statement l(file_->db(), "DELETE FROM layout WHERE landmark_id = ?");
    l.bind(1, id);
    l.exec();
  });
  if (removed == 0) throw ParamError(fmt::format("landmark store: no landmark with id {}", id));
}

std::map<int64_t, Eigen::Vector2d> LandmarkStore::layout(const ProceduralModel& model) const {
  std::map<int64_t, Eigen::Vector2d> out;
  if (!file_->tables().contains("layout")) return out;  // a store from before the layout, opened read-only
  file_->guard([&] {
    SQLite::Statement q(
        file_->db(),
        "SELECT layout.landmark_id, layout.x, layout.y FROM layout JOIN landmarks ON "
        "landmarks.id = layout.landmark_id WHERE landmarks.model = ? ORDER BY layout.landmark_id");
    q.bind(1, model.name());
    while (q.executeStep()) {
      const int64_t id = q.getColumn(0).getInt64();
      const SQLite::Column x = q.getColumn(1), y = q.getColumn(2);
      const bool numbers = (x.isFloat() || x.isInteger()) && (y.isFloat() || y.isInteger());
      if (!numbers || !std::isfinite(x.getDouble()) || !std::isfinite(y.getDouble()))
        throw FormatError(fmt::format("{}: layout row of landmark {}: position is not two finite numbers",
                                      file_->what(), id));
      out.emplace(id, Eigen::Vector2d(x.getDouble(), y.getDouble()));
    }
  });
  return out;
}

void LandmarkStore::set_layout(int64_t id, const Eigen::Vector2d& position) {
  if (!position.allFinite())
    throw ParamError(fmt::format("landmark store: layout position of landmark {} is not finite", id));
  file_->transaction([&] {
    SQLite::Statement q(file_->db(), "SELECT COUNT(*) FROM landmarks WHERE id = ?");
    q.bind(1, id);
    q.executeStep();
    if (q.getColumn(0).getInt64() == 0)
      throw ParamError(fmt::format("landmark store: no landmark with id {}", id));
    SQLite::Statement s(file_->db(),
                        "INSERT OR REPLACE INTO layout (landmark_id, x, y, moved_unix) VALUES (?,?,?,?)");
    s.bind(1, id);
    s.bind(2, position.x());
    s.bind(3, position.y());
    s.bind(4, now_unix());
    s.exec();
  });
}

void LandmarkStore::clear_layout(int64_t id) {
  file_->transaction([&] {
    SQLite::Statement s(file_->db(), "DELETE FROM layout WHERE landmark_id = ?");
    s.bind(1, id);
    s.exec();
  });
}

size_t LandmarkStore::count(const std::string& model) const {
  return file_->guard([&] {
    SQLite::Statement q(file_->db(), "SELECT COUNT(*) FROM landmarks WHERE model = ?");
    q.bind(1, model);
    q.executeStep();
    return static_cast<size_t>(q.getColumn(0).getInt64());
  });
}

}  // namespace procspace::kde
