#include "procspace/sampling/kde/landmark_store.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "procspace/models/error.hpp"
#include "procspace/storage/database.hpp"

namespace procspace::kde {
namespace {

using storage::checked_int;
using storage::checked_text;

// SQLite's DDL; storage::schema gives PostgreSQL's (docs/FORMATS.md).
constexpr const char* kTables =
    "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
    "CREATE TABLE IF NOT EXISTS landmarks (id INTEGER PRIMARY KEY AUTOINCREMENT, model TEXT NOT NULL,"
    " spec_hash TEXT NOT NULL, params TEXT NOT NULL, source TEXT NOT NULL, name TEXT NOT NULL DEFAULT '',"
    " created_unix INTEGER NOT NULL);"
    "CREATE INDEX IF NOT EXISTS landmarks_by_model ON landmarks (model);"
    "INSERT INTO meta (key, value) VALUES ('format', 'procspace-landmarks') ON CONFLICT DO NOTHING;"
    "INSERT INTO meta (key, value) VALUES ('version', '1') ON CONFLICT DO NOTHING;";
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

LandmarkStore::LandmarkStore(const std::string& location, StoreAccess access)
    : db_(storage::open_database(
          location,
          access == StoreAccess::kReadOnly ? storage::Access::kReadOnly : storage::Access::kReadWrite,
          fmt::format("landmark store '{}'", storage::redacted(location)))) {
  // Looked at before anything is written: only a new, empty file gets the tables (a PostgreSQL database
  // may hold other tables, e.g. a study's; it gets them when it has neither meta nor landmarks).
  std::set<std::string> tables = db_->tables();
  const bool sqlite = db_->engine() == storage::Engine::kSqlite;
  const bool fresh = sqlite ? tables.empty() : !tables.contains("meta") && !tables.contains("landmarks");
  // Rollback journal with full sync: a committed transaction survives a crash, an open one is undone.
  const auto journal = [&] {
    if (sqlite) db_->exec_script("PRAGMA journal_mode=DELETE; PRAGMA synchronous=FULL;");
  };
  if (fresh && !db_->read_only()) {
    journal();
    db_->transaction([&] {
      db_->serialize("procspace schema");  // processes starting at once create the tables once
      db_->exec_script(storage::schema(db_->engine(), kTables));
    });
    tables.insert({"meta", "landmarks"});
  }
  if (!tables.contains("meta") || !tables.contains("landmarks"))
    throw FormatError(
        fmt::format("{}: not a landmark database (it holds tables: {})", db_->what(),
                    tables.empty() ? std::string("none") : fmt::format("{}", fmt::join(tables, ", "))));
  std::string format, version;
  const storage::Result meta =
      db_->query("SELECT key, value FROM meta WHERE key IN ('format', 'version') ORDER BY key");
  for (size_t i = 0; i < meta.size(); ++i)
    (checked_text(meta.at(i, 0), db_->what()) == "format" ? format : version) =
        checked_text(meta.at(i, 1), db_->what());
  if (format != "procspace-landmarks" || version != std::to_string(kLandmarkStoreVersion))
    throw FormatError(fmt::format("{}: format '{}' version '{}', expected procspace-landmarks {}",
                                  db_->what(), format, version, kLandmarkStoreVersion));
  if (!db_->read_only()) {
    journal();
    if (!tables.contains("layout"))
      db_->transaction([&] {
        db_->serialize("procspace schema");
        db_->exec_script(storage::schema(db_->engine(), kLayoutTable));
      });
  }
}

LandmarkStore::~LandmarkStore() = default;

int64_t LandmarkStore::insert(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                              const std::string& name) {
  model.spec().validate(raw);
  const storage::Result r = db_->query(
      "INSERT INTO landmarks (model, spec_hash, params, source, name, created_unix) VALUES (?,?,?,?,?,?) "
      "RETURNING id",
      {model.name(), model.spec().hash(),
       nlohmann::json(raw).dump(-1, ' ', false, nlohmann::json::error_handler_t::strict),
       std::string(to_string(source)), name, now_unix()});
  return checked_int(r.at(0, 0), db_->what());
}

int64_t LandmarkStore::add(const ProceduralModel& model, const Params& raw, LandmarkSource source,
                           const std::string& name) {
  int64_t id = 0;
  db_->transaction([&] { id = insert(model, raw, source, name); });
  return id;
}

std::vector<int64_t> LandmarkStore::add_all(const ProceduralModel& model, const std::vector<Params>& raws,
                                            LandmarkSource source) {
  std::vector<int64_t> ids;
  db_->transaction([&] {
    for (const Params& raw : raws) ids.push_back(insert(model, raw, source, ""));
  });
  return ids;
}

size_t LandmarkStore::seed_presets(const ProceduralModel& model) {
  size_t added = 0;
  db_->transaction([&] {
    db_->serialize("procspace presets " + model.name());  // two processes seeding at once add them once
    for (const Preset& preset : model.presets()) {
      const storage::Result q = db_->query(
          "SELECT COUNT(*) FROM landmarks WHERE model = ? AND spec_hash = ? AND source = 'preset' AND name = "
          "?",
          {model.name(), model.spec().hash(), preset.name});
      if (checked_int(q.at(0, 0), db_->what()) > 0) continue;
      insert(model, model.spec().from_map(preset.values), LandmarkSource::kPreset, preset.name);
      ++added;
    }
  });
  return added;
}

std::vector<StoredLandmark> LandmarkStore::list(const ProceduralModel& model) const {
  const storage::Result q = db_->query(
      "SELECT id, model, spec_hash, params, source, name, created_unix FROM landmarks WHERE model = ? ORDER "
      "BY "
      "id",
      {model.name()});
  std::vector<StoredLandmark> out;
  const std::string hash = model.spec().hash();
  for (size_t i = 0; i < q.size(); ++i) {
    StoredLandmark l;
    l.id = checked_int(q.at(i, 0), fmt::format("{}: landmark row", db_->what()));
    const std::string what = fmt::format("landmark row {}", l.id);
    l.model = checked_text(q.at(i, 1), what);
    l.spec_hash = checked_text(q.at(i, 2), what);
    if (l.spec_hash != hash)
      throw FormatError(
          fmt::format("landmark row {} (model '{}'): spec hash {} does not match the model's {}", l.id,
                      l.model, l.spec_hash, hash));
    const nlohmann::json j = nlohmann::json::parse(checked_text(q.at(i, 3), what), nullptr, false);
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
    l.source = parse_source(checked_text(q.at(i, 4), what), l.id);
    l.name = checked_text(q.at(i, 5), what);
    l.created_unix = checked_int(q.at(i, 6), what);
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
  int64_t removed = 0;
  db_->transaction([&] {
    removed = db_->execute("DELETE FROM landmarks WHERE id = ?", {id});
    db_->execute("DELETE FROM layout WHERE landmark_id = ?", {id});
  });
  if (removed == 0) throw ParamError(fmt::format("landmark store: no landmark with id {}", id));
}

std::map<int64_t, Eigen::Vector2d> LandmarkStore::layout(const ProceduralModel& model) const {
  std::map<int64_t, Eigen::Vector2d> out;
  if (!db_->tables().contains("layout")) return out;  // a store from before the layout, opened read-only
  const storage::Result q = db_->query(
      "SELECT layout.landmark_id, layout.x, layout.y FROM layout JOIN landmarks ON landmarks.id = "
      "layout.landmark_id WHERE landmarks.model = ? ORDER BY layout.landmark_id",
      {model.name()});
  for (size_t i = 0; i < q.size(); ++i) {
    const int64_t id = checked_int(q.at(i, 0), fmt::format("{}: layout row", db_->what()));
    const auto number = [](const storage::Value& v) {
      return std::holds_alternative<double>(v) || std::holds_alternative<int64_t>(v);
    };
    const storage::Field x = q.at(i, 1), y = q.at(i, 2);
    const std::string what = fmt::format("{}: layout row of landmark {}", db_->what(), id);
    if (!number(x.value) || !number(y.value) || !std::isfinite(storage::checked_real(x, what)) ||
        !std::isfinite(storage::checked_real(y, what)))
      throw FormatError(fmt::format("{}: position is not two finite numbers", what));
    out.emplace(id, Eigen::Vector2d(storage::checked_real(x, what), storage::checked_real(y, what)));
  }
  return out;
}

void LandmarkStore::set_layout(int64_t id, const Eigen::Vector2d& position) {
  if (!position.allFinite())
    throw ParamError(fmt::format("landmark store: layout position of landmark {} is not finite", id));
  db_->transaction([&] {
    if (db_->query("SELECT 1 FROM landmarks WHERE id = ?", {id}).empty())
      throw ParamError(fmt::format("landmark store: no landmark with id {}", id));
    db_->execute(
        "INSERT INTO layout (landmark_id, x, y, moved_unix) VALUES (?,?,?,?) ON CONFLICT (landmark_id) DO "
        "UPDATE SET x = excluded.x, y = excluded.y, moved_unix = excluded.moved_unix",
        {id, position.x(), position.y(), now_unix()});
  });
}

void LandmarkStore::clear_layout(int64_t id) {
  db_->transaction([&] { db_->execute("DELETE FROM layout WHERE landmark_id = ?", {id}); });
}

size_t LandmarkStore::count(const std::string& model) const {
  const storage::Result q = db_->query("SELECT COUNT(*) FROM landmarks WHERE model = ?", {model});
  return static_cast<size_t>(checked_int(q.at(0, 0), db_->what()));
}

}  // namespace procspace::kde
