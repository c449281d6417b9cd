#include "procspace/study/study_db.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/storage/database.hpp"

namespace procspace::study {
namespace {

using storage::checked_int;
using storage::checked_optional_int;
using storage::checked_optional_text;
using storage::checked_text;
using storage::Engine;
using storage::Value;

// A JSON array of finite numbers in [min, max] (empty text: none). Throws FormatError naming `what`.
template <class T>
std::vector<T> json_array(const std::string& text, const std::string& what,
                          double min = -std::numeric_limits<double>::max(),
                          double max = std::numeric_limits<double>::max()) {
  if (text.empty()) return {};
  const nlohmann::json j = parse_json(text, what);
  if (!j.is_array()) throw FormatError(fmt::format("{} is not a JSON array of numbers", what));
  std::vector<T> out;
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number()) throw FormatError(fmt::format("{}[{}] is {}, not a number", what, i, j[i].dump()));
    const double v = j[i].get<double>();
    if (!(v >= min && v <= max))
      throw FormatError(fmt::format("{}[{}] is {}, outside [{}, {}]", what, i, v, min, max));
    out.push_back(static_cast<T>(v));
  }
  return out;
}

std::string join_names(const std::set<std::string>& names) {
  return names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "));
}

Interface interface_column(const std::string& name, const std::string& what) {
  const auto i = parse_interface(name);
  if (!i) throw FormatError(fmt::format("{}: unknown interface \"{}\"", what, name));
  return *i;
}

TaskKind kind_column(const std::string& name, const std::string& what) {
  for (TaskKind k : {TaskKind::kDesign, TaskKind::kReplicate})
    if (name == to_string(k)) return k;
  throw FormatError(fmt::format("{}: unknown task kind \"{}\" (design, replicate)", what, name));
}

// Ties of created_ms in insertion order: SQLite's rowid; PostgreSQL has none, the id decides.
const char* insertion_order(const storage::Database& db) {
  return db.engine() == Engine::kSqlite ? "rowid" : "id";
}

std::string row_name(const Value& v) {
  if (const auto* n = std::get_if<int64_t>(&v)) return std::to_string(*n);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return "?";
}

// The rows of a participant's table (tasks, answers) in participant order: `columns` starts with
// t.participant_id; read(s, i, row, r) fills the rest of r from s's row i and returns how it names the row in
// errors. Throws FormatError for a row whose participant does not exist (an orphan).
template <class Row, class Read>
std::vector<Row> participant_rows(const storage::Database& db, const std::string& path,
                                  const std::string& table, const std::string& columns,
                                  const std::string& order, const char* noun, Read read) {
  const storage::Result s =
      db.query(fmt::format("SELECT {}, p.id, t.{} FROM {} t LEFT JOIN participants p ON p.id = "
                           "t.participant_id ORDER BY p.created_ms, p.{}, {}",
                           columns, db.row_id(), table, insertion_order(db), order));
  const size_t n = s.columns.size();
  std::vector<Row> out;
  for (size_t i = 0; i < s.size(); ++i) {
    const std::string row =
        fmt::format("study database {}: {} row {}", path, table, row_name(s.rows[i][n - 1]));
    Row r;
    r.participant_id = checked_text(s.at(i, 0), row);
    const std::string what = read(s, i, row, r);
    if (checked_optional_text(s.at(i, n - 2), what) != r.participant_id)
      throw FormatError(
          fmt::format("{}: no participant {} exists (an orphan {})", what, r.participant_id, noun));
    out.push_back(std::move(r));
  }
  return out;
}

// The tables every study database has; the ones a plain interaction log may hold instead.
const std::set<std::string> kStudyTables{"study_meta", "participants", "tasks", "answers", "interactions"};
const std::set<std::string> kLogTables{"interactions", "sqlite_sequence"};

// SQLite's DDL; storage::schema gives PostgreSQL's (docs/FORMATS.md shows both).
constexpr const char* kSchema = R"(
CREATE TABLE IF NOT EXISTS study_meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS participants (id TEXT PRIMARY KEY, group_index INTEGER NOT NULL,
  group_name TEXT NOT NULL, simulated INTEGER NOT NULL, seed INTEGER NOT NULL, created_ms INTEGER NOT NULL,
  finished_ms INTEGER);
CREATE TABLE IF NOT EXISTS tasks (participant_id TEXT NOT NULL REFERENCES participants(id),
  task_index INTEGER NOT NULL, kind TEXT NOT NULL, interface TEXT NOT NULL, label TEXT NOT NULL,
  started_ms INTEGER NOT NULL, ended_ms INTEGER, final_params TEXT, final_latent TEXT, satisfied INTEGER,
  timed_out INTEGER NOT NULL DEFAULT 0, PRIMARY KEY (participant_id, task_index));
CREATE TABLE IF NOT EXISTS answers (participant_id TEXT NOT NULL REFERENCES participants(id),
  item_id TEXT NOT NULL, interface TEXT NOT NULL, value INTEGER NOT NULL,
  PRIMARY KEY (participant_id, item_id, interface));
CREATE TABLE IF NOT EXISTS interactions (id INTEGER PRIMARY KEY AUTOINCREMENT, session_id TEXT NOT NULL,
  timestamp_ms INTEGER NOT NULL, pane TEXT NOT NULL, action TEXT NOT NULL, latent TEXT NOT NULL,
  params TEXT NOT NULL, participant_id TEXT, task_index INTEGER, seq INTEGER);
)";

}  // namespace

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string random_id(int hex_digits) {
  if (hex_digits < 1 || hex_digits > 16)
    throw Error(fmt::format("random_id: {} hex digits, not 1 to 16", hex_digits));
  std::random_device device;
  std::mt19937_64 rng((uint64_t(device()) << 32) ^ device() ^
                      uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()));
  return fmt::format("{:0{}x}", rng() >> (64 - 4 * hex_digits), hex_digits);
}

std::string new_participant_id() {
  return random_id(12);
}

namespace {

// study_meta's value for key, if any.
std::optional<std::string> meta_value(const storage::Database& db, const char* key) {
  const storage::Result r = db.query("SELECT value FROM study_meta WHERE key = ?", {std::string(key)});
  if (r.empty()) return std::nullopt;
  return checked_text(r.at(0, 0), fmt::format("{}: study_meta {}", db.what(), key));
}

std::string seat_key(const std::string& participant_id) {
  return "procspace participant " + participant_id;
}

}  // namespace

StudyDb::StudyDb(const std::string& location, DbAccess access)
    : path_(storage::redacted(location)),
      db_(storage::open_database(
          location, access == DbAccess::kReadOnly ? storage::Access::kReadOnly : storage::Access::kReadWrite,
          fmt::format("study database {}", path_))) {
  const auto check_version = [&](const std::string& v) {
    if (v != std::to_string(kStudyDbVersion))
      throw FormatError(fmt::format("study database {}: schema version {} (this build reads {})", path_, v,
                                    kStudyDbVersion));
  };
  // Looked at before anything is written: garbage fails here, another SQLite database is refused untouched
  // (a PostgreSQL database may hold other tables, e.g. a landmark store's).
  const std::set<std::string> tables = db_->tables();
  const bool log_only = std::includes(kLogTables.begin(), kLogTables.end(), tables.begin(), tables.end());
  const bool sqlite = db_->engine() == Engine::kSqlite;
  if (!tables.contains("study_meta") && (db_->read_only() || (sqlite && !log_only)))
    throw FormatError(
        fmt::format("study database {}: not a study database (no study_meta table; it holds tables: {})",
                    path_, join_names(tables)));
  if (db_->read_only()) {
    for (const std::string& table : kStudyTables)
      if (!tables.contains(table))
        throw FormatError(fmt::format("study database {}: the {} table is missing", path_, table));
    const std::set<std::string> columns = db_->columns("interactions");
    for (const char* column : {"participant_id", "task_index", "seq"})
      if (!columns.contains(column))
        throw FormatError(fmt::format(
            "study database {}: interactions has no {} column (a log from an older build: open it "
            "read-write once)",
            path_, column));
    check_version(meta_value(*db_, "schema_version").value_or("(none)"));
    return;
  }
  if (sqlite) {
    db_->exec_script("PRAGMA journal_mode=WAL");
    db_->exec_script("PRAGMA synchronous=FULL");  // a committed row survives power loss, not only a kill
  }
  db_->transaction([&] {
    db_->serialize("procspace schema");  // seats starting at once create the tables once
    db_->exec_script(storage::schema(db_->engine(), kSchema));
    // An interaction log written before the study columns existed gains them.
    const std::set<std::string> columns = db_->columns("interactions");
    for (const char* column : {"participant_id TEXT", "task_index INTEGER", "seq INTEGER"})
      if (!columns.contains(std::string(column).substr(0, std::string(column).find(' '))))
        db_->exec_script(
            storage::schema(db_->engine(), fmt::format("ALTER TABLE interactions ADD COLUMN {}", column)));
    db_->exec_script(
        "CREATE UNIQUE INDEX IF NOT EXISTS interactions_task_seq ON interactions (participant_id, "
        "task_index, seq)");
    if (const auto v = meta_value(*db_, "schema_version"))
      check_version(*v);
    else
      db_->execute("INSERT INTO study_meta (key, value) VALUES ('schema_version', ?)",
                   {std::to_string(kStudyDbVersion)});
  });
}

StudyDb::~StudyDb() = default;

void StudyDb::bind(const Study& study) {
  study.validate();
  const std::string text = to_json(study);
  db_->transaction([&] {
    db_->serialize("procspace study_meta");
    if (const auto bound = meta_value(*db_, "study")) {
      if (*bound != text)
        throw ValidationError(fmt::format(
            "study database {} already holds study \"{}\"; use a new database for a different study", path_,
            parse_study(*bound, path_).name));
      return;
    }
    db_->execute("INSERT INTO study_meta (key, value) VALUES ('study', ?), ('epoch_ms', ?)",
                 {text, std::to_string(now_ms())});
  });
}

bool StudyDb::has_study() const {
  return meta_value(*db_, "study").has_value();
}

Study StudyDb::study() const {
  const auto text = meta_value(*db_, "study");
  if (!text) throw FormatError(fmt::format("study database {}: no study is bound to it", path_));
  return parse_study(*text, path_ + " (study_meta.study)");
}

int64_t StudyDb::epoch_ms() const {
  const auto text = meta_value(*db_, "epoch_ms");
  if (!text) throw FormatError(fmt::format("study database {}: no study is bound to it", path_));
  try {
    size_t used = 0;
    const int64_t ms = std::stoll(*text, &used);
    if (used == text->size() && ms >= 0) return ms;
  } catch (const std::logic_error&) {
  }
  throw FormatError(fmt::format("study database {}: study_meta epoch_ms is '{}', not milliseconds since 1970",
                                path_, *text));
}

void StudyDb::insert_participant(const ParticipantRow& row) {
  if (!db_->query("SELECT 1 FROM participants WHERE id = ?", {row.id}).empty())
    throw ValidationError(fmt::format("study database {}: participant {} already exists", path_, row.id));
  db_->execute(
      "INSERT INTO participants (id, group_index, group_name, simulated, seed, created_ms, finished_ms) "
      "VALUES (?, ?, ?, ?, ?, ?, NULL)",
      {row.id, int64_t(row.group_index), row.group_name, int64_t(row.simulated), int64_t(row.seed),
       row.created_ms});
}

void StudyDb::add_participant(const ParticipantRow& row) {
  db_->transaction([&] { insert_participant(row); });
}

std::optional<ParticipantRow> StudyDb::claim_participant(const ClaimFill& fill) {
  std::optional<ParticipantRow> claimed;
  db_->transaction([&] {
    db_->serialize("procspace participants");
    ParticipantRow row;
    if (!fill(participants(), row)) return;
    insert_participant(row);
    if (!db_->try_hold(seat_key(row.id)))
      throw ValidationError(
          fmt::format("study database {}: participant {} is held by another seat", path_, row.id));
    claimed = row;
  });
  return claimed;
}

bool StudyDb::hold(const std::string& participant_id) {
  return db_->try_hold(seat_key(participant_id));
}

std::vector<ParticipantRow> StudyDb::participants() const {
  const storage::Result s = db_->query(fmt::format(
      "SELECT {}, id, group_index, group_name, simulated, seed, created_ms, finished_ms FROM participants "
      "ORDER BY created_ms, {}",
      db_->row_id(), insertion_order(*db_)));
  std::vector<ParticipantRow> out;
  for (size_t i = 0; i < s.size(); ++i) {
    const std::string row =
        fmt::format("study database {}: participants row {}", path_, row_name(s.rows[i][0]));
    ParticipantRow r;
    r.id = checked_text(s.at(i, 1), row);
    const std::string what = fmt::format("{} (participant {})", row, r.id);
    r.group_index = int(checked_int(s.at(i, 2), what, 0, std::numeric_limits<int>::max()));
    r.group_name = checked_text(s.at(i, 3), what);
    r.simulated = checked_int(s.at(i, 4), what, 0, 1) != 0;
    r.seed = uint64_t(checked_int(s.at(i, 5), what));
    r.created_ms = checked_int(s.at(i, 6), what, 0);
    r.finished_ms = checked_optional_int(s.at(i, 7), what, 0).value_or(-1);
    out.push_back(r);
  }
  return out;
}

std::optional<ParticipantRow> StudyDb::participant(const std::string& id) const {
  for (ParticipantRow& r : participants())
    if (r.id == id) return r;
  return std::nullopt;
}

void StudyDb::finish_participant(const std::string& id, int64_t finished_ms) {
  db_->transaction([&] {
    db_->execute("UPDATE participants SET finished_ms = ? WHERE id = ? AND finished_ms IS NULL",
                 {finished_ms, id});
  });
}

std::vector<size_t> StudyDb::group_counts(size_t groups) const {
  return study::group_counts(participants(), groups);
}

void StudyDb::start_task(const TaskRow& row) {
  db_->transaction([&] {
    db_->execute(
        "INSERT INTO tasks (participant_id, task_index, kind, interface, label, started_ms) VALUES (?, ?, ?, "
        "?, ?, ?) ON CONFLICT DO NOTHING",
        {row.participant_id, int64_t(row.task_index), std::string(to_string(row.kind)),
         std::string(to_string(row.interface)), row.label, row.started_ms});
  });
}

void StudyDb::end_task(const std::string& participant_id, int task_index, int64_t ended_ms,
                       const std::vector<double>& final_params, const std::vector<float>& final_latent,
                       int satisfied, bool timed_out) {
  db_->transaction([&] {
    const int64_t changed = db_->execute(
        "UPDATE tasks SET ended_ms = ?, final_params = ?, final_latent = ?, satisfied = ?, timed_out = ? "
        "WHERE participant_id = ? AND task_index = ? AND ended_ms IS NULL",
        {ended_ms, nlohmann::json(final_params).dump(), nlohmann::json(final_latent).dump(),
         satisfied >= 0 ? Value(int64_t(satisfied)) : Value(), int64_t(timed_out), participant_id,
         int64_t(task_index)});
    if (changed != 1)
      throw ValidationError(
          fmt::format("study database {}: participant {} task {} is not started or already ended", path_,
                      participant_id, task_index));
  });
}

std::vector<TaskRow> StudyDb::tasks() const {
  return participant_rows<TaskRow>(
      *db_, path_, "tasks",
      "t.participant_id, t.task_index, t.kind, t.interface, t.label, t.started_ms, t.ended_ms, "
      "t.final_params, t.final_latent, t.satisfied, t.timed_out",
      "t.task_index", "task", [&](const storage::Result& s, size_t i, const std::string& row, TaskRow& r) {
        r.task_index = int(checked_int(s.at(i, 1), row, 0, std::numeric_limits<int>::max()));
        const std::string what =
            fmt::format("{} (participant {} task {})", row, r.participant_id, r.task_index);
        r.kind = kind_column(checked_text(s.at(i, 2), what), what);
        r.interface = interface_column(checked_text(s.at(i, 3), what), what);
        r.label = checked_text(s.at(i, 4), what);
        r.started_ms = checked_int(s.at(i, 5), what, 0);
        if (const auto ended = checked_optional_int(s.at(i, 6), what)) {
          if (*ended < r.started_ms)
            throw FormatError(
                fmt::format("{}: ended_ms {} is before started_ms {}", what, *ended, r.started_ms));
          r.ended_ms = *ended;
        }
        r.final_params = json_array<double>(checked_optional_text(s.at(i, 7), what).value_or(""),
                                            what + " final_params", 0.0, 1.0);
        r.final_latent =
            json_array<float>(checked_optional_text(s.at(i, 8), what).value_or(""), what + " final_latent",
                              -std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
        r.satisfied = int(checked_optional_int(s.at(i, 9), what, 0, 1).value_or(-1));
        r.timed_out = checked_int(s.at(i, 10), what, 0, 1) != 0;
        return what;
      });
}

std::optional<TaskRow> StudyDb::task(const std::string& participant_id, int task_index) const {
  for (TaskRow& r : tasks())
    if (r.participant_id == participant_id && r.task_index == task_index) return r;
  return std::nullopt;
}

bool StudyDb::record(const Event& e) {
  bool inserted = false;
  db_->transaction([&] {
    int64_t seq = e.participant_id.empty() && e.seq == kNextSeq ? -1 : e.seq;
    if (seq == kNextSeq) {
      db_->serialize(fmt::format("procspace seq {} {}", e.participant_id, e.task_index));
      seq = next_seq(e.participant_id, e.task_index);
    }
    const bool in_study = !e.participant_id.empty();
    inserted = db_->execute(
                   "INSERT INTO interactions (session_id, timestamp_ms, pane, action, latent, params, "
                   "participant_id, task_index, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?) ON CONFLICT "
                   "DO NOTHING",
                   {e.session_id, e.timestamp_ms, e.pane, e.action, nlohmann::json(e.latent).dump(),
                    nlohmann::json(e.params).dump(), in_study ? Value(e.participant_id) : Value(),
                    in_study ? Value(int64_t(e.task_index)) : Value(), seq >= 0 ? Value(seq) : Value()}) == 1;
  });
  return inserted;
}

std::vector<Event> StudyDb::events() const {
  const storage::Result s = db_->query(
      "SELECT id, session_id, timestamp_ms, pane, action, latent, params, participant_id, task_index, seq "
      "FROM interactions ORDER BY id");
  std::vector<Event> out;
  for (size_t i = 0; i < s.size(); ++i) {
    Event e;
    e.id = checked_int(s.at(i, 0), fmt::format("study database {}: interactions", path_));
    const std::string what = fmt::format("study database {}: interactions row {}", path_, e.id);
    e.session_id = checked_text(s.at(i, 1), what);
    e.timestamp_ms = checked_int(s.at(i, 2), what);
    e.pane = checked_text(s.at(i, 3), what);
    e.action = checked_text(s.at(i, 4), what);
    e.latent = json_array<float>(checked_text(s.at(i, 5), what), what + " latent",
                                 -std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
    e.params = json_array<double>(checked_text(s.at(i, 6), what), what + " params", 0.0, 1.0);
    e.participant_id = checked_optional_text(s.at(i, 7), what).value_or("");
    e.task_index =
        int(checked_optional_int(s.at(i, 8), what, 0, std::numeric_limits<int>::max()).value_or(-1));
    e.seq = checked_optional_int(s.at(i, 9), what, 0).value_or(-1);
    out.push_back(std::move(e));
  }
  return out;
}

int64_t StudyDb::next_seq(const std::string& participant_id, int task_index) const {
  const storage::Result s =
      db_->query("SELECT MAX(seq) FROM interactions WHERE participant_id = ? AND task_index = ?",
                 {participant_id, int64_t(task_index)});
  const auto largest =
      checked_optional_int(s.at(0, 0), fmt::format("study database {}: interactions", path_));
  return largest ? *largest + 1 : 0;
}

void StudyDb::answer(const Answer& a) {
  db_->transaction([&] {
    db_->execute(
        "INSERT INTO answers (participant_id, item_id, interface, value) VALUES (?, ?, ?, ?) ON CONFLICT "
        "(participant_id, item_id, interface) DO UPDATE SET value = excluded.value",
        {a.participant_id, a.item_id, a.interface, int64_t(a.value)});
  });
}

std::vector<Answer> StudyDb::answers() const {
  return participant_rows<Answer>(
      *db_, path_, "answers", "t.participant_id, t.item_id, t.interface, t.value", "t.item_id, t.interface",
      "answer", [&](const storage::Result& s, size_t i, const std::string& row, Answer& a) {
        a.item_id = checked_text(s.at(i, 1), row);
        a.interface = checked_text(s.at(i, 2), row);
        const std::string what = fmt::format("{} (participant {} item {})", row, a.participant_id, a.item_id);
        a.value = int(
            checked_int(s.at(i, 3), what, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
        return what;
      });
}

void StudyDb::copy_from(const StudyDb& source) {
  check_rows(source, source.study());
  const storage::Result meta =
      source.db_->query("SELECT key, value FROM study_meta WHERE key <> 'schema_version'");
  db_->transaction([&] {
    db_->serialize("procspace participants");
    if (has_study() || !participants().empty() || !events().empty())
      throw ValidationError(
          fmt::format("study database {} already holds a study; copy into an empty one", path_));
    for (const auto& row : meta.rows)
      db_->execute("INSERT INTO study_meta (key, value) VALUES (?, ?)", {row[0], row[1]});
    for (const ParticipantRow& p : source.participants()) {
      insert_participant(p);
      if (p.finished_ms >= 0)
        db_->execute("UPDATE participants SET finished_ms = ? WHERE id = ?", {p.finished_ms, p.id});
    }
    for (const TaskRow& t : source.tasks()) {
      const bool ended = t.ended_ms >= 0;
      db_->execute(
          "INSERT INTO tasks (participant_id, task_index, kind, interface, label, started_ms, ended_ms, "
          "final_params, final_latent, satisfied, timed_out) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          {t.participant_id, int64_t(t.task_index), std::string(to_string(t.kind)),
           std::string(to_string(t.interface)), t.label, t.started_ms, ended ? Value(t.ended_ms) : Value(),
           ended ? Value(nlohmann::json(t.final_params).dump()) : Value(),
           ended ? Value(nlohmann::json(t.final_latent).dump()) : Value(),
           t.satisfied >= 0 ? Value(int64_t(t.satisfied)) : Value(), int64_t(t.timed_out)});
    }
    for (const Answer& a : source.answers()) answer(a);
    const std::vector<Event> events = source.events();
    for (const Event& e : events) {
      const bool in_study = !e.participant_id.empty();
      db_->execute(
          "INSERT INTO interactions (id, session_id, timestamp_ms, pane, action, latent, params, "
          "participant_id, "
          "task_index, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          {e.id, e.session_id, e.timestamp_ms, e.pane, e.action, nlohmann::json(e.latent).dump(),
           nlohmann::json(e.params).dump(), in_study ? Value(e.participant_id) : Value(),
           in_study ? Value(int64_t(e.task_index)) : Value(), e.seq >= 0 ? Value(e.seq) : Value()});
    }
    // SQLite's AUTOINCREMENT follows explicit ids; PostgreSQL's identity continues after the largest.
    if (db_->engine() == Engine::kPostgres && !events.empty())
      db_->query(
          "SELECT setval(pg_get_serial_sequence('interactions', 'id'), (SELECT MAX(id) FROM interactions))");
  });
}

std::vector<size_t> group_counts(const std::vector<ParticipantRow>& participants, size_t groups) {
  std::vector<size_t> counts(groups, 0);
  for (const ParticipantRow& r : participants)
    if (r.group_index >= 0 && size_t(r.group_index) < groups) ++counts[size_t(r.group_index)];
  return counts;
}

size_t resume_task(const Study& study, const StudyDb& db, const std::string& participant_id) {
  for (size_t t = 0; t < study.tasks.size(); ++t) {
    const auto row = db.task(participant_id, int(t));
    if (!row || row->ended_ms < 0) return t;
  }
  return study.tasks.size();
}

void check_rows(const StudyDb& db, const Study& study) {
  const std::vector<Group> all_groups = groups(study);
  const size_t param_count = model(study.model).spec().size();
  const std::string where = fmt::format("study database {}", db.path());
  std::map<std::string, const Group*> group_of;
  const std::vector<ParticipantRow> participants = db.participants();
  for (const ParticipantRow& p : participants) {
    const std::string what = fmt::format("{}: participant {}", where, p.id);
    if (size_t(p.group_index) >= all_groups.size())
      throw FormatError(fmt::format("{}: group_index {} is not one of the study's {} groups", what,
                                    p.group_index, all_groups.size()));
    const Group& g = all_groups[size_t(p.group_index)];
    if (p.group_name != g.name)
      throw FormatError(fmt::format("{}: group_name '{}' is not group {}'s name '{}'", what, p.group_name,
                                    p.group_index, g.name));
    group_of[p.id] = &g;
  }
  const auto check_params = [&](const std::vector<double>& params, const std::string& what) {
    if (!params.empty() && params.size() != param_count)
      throw FormatError(fmt::format("{} has {} values, the '{}' model has {} parameters", what, params.size(),
                                    study.model, param_count));
  };
  for (const TaskRow& t : db.tasks()) {
    const std::string what = fmt::format("{}: participant {} task {}", where, t.participant_id, t.task_index);
    if (size_t(t.task_index) >= study.tasks.size())
      throw FormatError(fmt::format("{}: task_index {} is not one of the study's {} tasks", what,
                                    t.task_index, study.tasks.size()));
    const Task& task = study.tasks[size_t(t.task_index)];
    if (t.kind != task.kind)
      throw FormatError(
          fmt::format("{}: kind {} is not the study's {}", what, to_string(t.kind), to_string(task.kind)));
    const Interface expected = task_interface(study, *group_of.at(t.participant_id), size_t(t.task_index));
    if (t.interface != expected)
      throw FormatError(fmt::format("{}: interface {} is not its group's {}", what, to_string(t.interface),
                                    to_string(expected)));
    check_params(t.final_params, what + " final_params");
  }
  for (const Answer& a : db.answers()) {
    const std::string what =
        fmt::format("{}: answer of participant {} to {}", where, a.participant_id, a.item_id);
    const auto item = std::find_if(study.questionnaire.items.begin(), study.questionnaire.items.end(),
                                   [&](const LikertItem& i) { return i.id == a.item_id; });
    if (item == study.questionnaire.items.end())
      throw FormatError(fmt::format("{}: the study has no questionnaire item '{}'", what, a.item_id));
    if (!a.interface.empty() && std::find(study.interfaces.begin(), study.interfaces.end(),
                                          parse_interface(a.interface)) == study.interfaces.end())
      throw FormatError(fmt::format("{}: interface '{}' is not one of the study's", what, a.interface));
    if (a.value < 1 || a.value > study.questionnaire.scale)
      throw FormatError(fmt::format("{}: value {} is outside the Likert scale 1..{}", what, a.value,
                                    study.questionnaire.scale));
  }
  for (const Event& e : db.events()) {
    const std::string what = fmt::format("{}: interactions row {}", where, e.id);
    if (!e.participant_id.empty()) {
      if (!group_of.contains(e.participant_id))
        throw FormatError(
            fmt::format("{}: no participant {} exists (an orphan event)", what, e.participant_id));
      if (size_t(e.task_index) > study.tasks.size())  // tasks.size(): the study's steps outside a task
        throw FormatError(fmt::format("{}: task_index {} is not one of the study's {} tasks", what,
                                      e.task_index, study.tasks.size()));
    }
    check_params(e.params, what + " params");
  }
}

}  // namespace procspace::study
