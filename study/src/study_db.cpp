#include "procspace/study/study_db.hpp"

#include <fmt/format.h>
#include <sqlite3.h>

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

namespace procspace::study {
namespace {

// A prepared statement, finalized on every path out of its scope; bind/step helpers report the file.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& path, const char* sql) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw IoError(fmt::format("study database {}: {} ({})", path, sqlite3_errmsg(db), sql));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& text(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), -1, SQLITE_TRANSIENT);
    return *this;
  }
  Statement& integer(int i, int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  bool step() {  // true while a row is available
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw IoError(fmt::format("study database {}: {}", path_, sqlite3_errmsg(db_)));
  }
  std::string column_text(int c) const {
    const unsigned char* t = sqlite3_column_text(stmt_, c);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  int64_t column_int(int c, int64_t if_null = 0) const {
    return sqlite3_column_type(stmt_, c) == SQLITE_NULL ? if_null : sqlite3_column_int64(stmt_, c);
  }

  // Checked reads for the row readers: a value of another SQLite type ('yesterday' in an INTEGER column,
  // NULL where none is allowed) or outside [min, max] is a FormatError naming `row` and the column.
  int64_t checked_int(int c, const std::string& row, int64_t min = std::numeric_limits<int64_t>::min(),
                      int64_t max = std::numeric_limits<int64_t>::max()) const {
    if (sqlite3_column_type(stmt_, c) != SQLITE_INTEGER)
      throw FormatError(fmt::format("{}: {} is {}, not an integer", row, name(c), shown(c)));
    const int64_t v = sqlite3_column_int64(stmt_, c);
    if (v < min || v > max)
      throw FormatError(fmt::format("{}: {} is {}, outside [{}, {}]", row, name(c), v, min, max));
    return v;
  }
  std::optional<int64_t> checked_optional_int(int c, const std::string& row,
                                              int64_t min = std::numeric_limits<int64_t>::min(),
                                              int64_t max = std::numeric_limits<int64_t>::max()) const {
    if (sqlite3_column_type(stmt_, c) == SQLITE_NULL) return std::nullopt;
    return checked_int(c, row, min, max);
  }
  std::string checked_text(int c, const std::string& row) const {
    if (sqlite3_column_type(stmt_, c) != SQLITE_TEXT)
      throw FormatError(fmt::format("{}: {} is {}, not text", row, name(c), shown(c)));
    return column_text(c);
  }
  std::optional<std::string> checked_optional_text(int c, const std::string& row) const {
    if (sqlite3_column_type(stmt_, c) == SQLITE_NULL) return std::nullopt;
    return checked_text(c, row);
  }

 private:
  std::string name(int c) const {
    const char* n = sqlite3_column_name(stmt_, c);
    return n ? n : fmt::format("column {}", c);
  }
  std::string shown(int c) const {
    switch (sqlite3_column_type(stmt_, c)) {
      case SQLITE_NULL:
        return "NULL";
      case SQLITE_INTEGER:
        return std::to_string(sqlite3_column_int64(stmt_, c));
      case SQLITE_FLOAT:
        return fmt::format("{}", sqlite3_column_double(stmt_, c));
      case SQLITE_TEXT:
        return fmt::format("'{}'", column_text(c));
      default:
        return "a blob";
    }
  }
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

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

// The tables every study database has; the ones a plain interaction log may hold instead.
const std::set<std::string> kStudyTables{"study_meta", "participants", "tasks", "answers", "interactions"};
const std::set<std::string> kLogTables{"interactions", "sqlite_sequence"};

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

std::string new_participant_id() {
  std::random_device device;
  std::mt19937_64 rng((uint64_t(device()) << 32) ^ device() ^
                      uint64_t(std::chrono::steady_clock::now().time_since_epoch().count()));
  return fmt::format("{:012x}", rng() & 0xffffffffffffULL);
}

StudyDb::StudyDb(const std::string& path, DbAccess access) : path_(path) {
  const bool read_only = access == DbAccess::kReadOnly;
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string message = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw IoError(fmt::format("study database {}: cannot open ({})", path, message));
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    // Looked at before anything is written: garbage fails here, another database is refused untouched.
    std::set<std::string> tables;
    try {
      Statement list(db_, path_, "SELECT name FROM sqlite_master WHERE type = 'table'");
      while (list.step()) tables.insert(list.column_text(0));
    } catch (const IoError&) {
      throw FormatError(
          fmt::format("study database {}: not a study database ({})", path_, sqlite3_errmsg(db_)));
    }
    const bool log_only = std::includes(kLogTables.begin(), kLogTables.end(), tables.begin(), tables.end());
    if (!tables.contains("study_meta") && (read_only || !log_only))
      throw FormatError(
          fmt::format("study database {}: not a study database (no study_meta table; it holds tables: {})",
                      path_, join_names(tables)));
    if (read_only) {
      for (const std::string& table : kStudyTables)
        if (!tables.contains(table))
          throw FormatError(fmt::format("study database {}: the {} table is missing", path_, table));
      std::set<std::string> columns;
      Statement info(db_, path_, "PRAGMA table_info(interactions)");
      while (info.step()) columns.insert(info.column_text(1));
      for (const char* column : {"participant_id", "task_index", "seq"})
        if (!columns.contains(column))
          throw FormatError(fmt::format(
              "study database {}: interactions has no {} column (a log from an older build: open it "
              "read-write once)",
              path_, column));
      Statement version(db_, path_, "SELECT value FROM study_meta WHERE key = 'schema_version'");
      const std::string v = version.step() ? version.column_text(0) : "(none)";
      if (v != std::to_string(kStudyDbVersion))
        throw FormatError(fmt::format("study database {}: schema version {} (this build reads {})", path_, v,
                                      kStudyDbVersion));
      return;
    }
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=FULL");  // a committed row survives power loss, not only a killed process
    transaction([&] {
      exec(kSchema);
      // An interaction log written before the study columns existed gains them.
      std::set<std::string> columns;
      Statement info(db_, path_, "PRAGMA table_info(interactions)");
      while (info.step()) columns.insert(info.column_text(1));
      for (const char* column : {"participant_id TEXT", "task_index INTEGER", "seq INTEGER"})
        if (!columns.contains(std::string(column).substr(0, std::string(column).find(' '))))
          exec(fmt::format("ALTER TABLE interactions ADD COLUMN {}", column));
      exec(
          "CREATE UNIQUE INDEX IF NOT EXISTS interactions_task_seq ON interactions (participant_id, "
          "task_index, seq)");
      Statement version(db_, path_, "SELECT value FROM study_meta WHERE key = 'schema_version'");
      if (version.step()) {
        const std::string v = version.column_text(0);
        if (v != std::to_string(kStudyDbVersion))
          throw FormatError(fmt::format("study database {}: schema version {} (this build reads {})", path_,
                                        v, kStudyDbVersion));
      } else {
        exec(fmt::format("INSERT INTO study_meta (key, value) VALUES ('schema_version', '{}')",
                         kStudyDbVersion));
      }
    });
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

StudyDb::~StudyDb() {
  sqlite3_close(db_);
}

void StudyDb::exec(const std::string& sql) const {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    throw IoError(fmt::format("study database {}: {}", path_, message));
  }
}

template <class Fn>
void StudyDb::transaction(Fn&& fn) {
  exec("BEGIN IMMEDIATE");
  try {
    fn();
    exec("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

void StudyDb::bind(const Study& study) {
  study.validate();
  const std::string text = to_json(study);
  transaction([&] {
    Statement get(db_, path_, "SELECT value FROM study_meta WHERE key = 'study'");
    if (get.step()) {
      if (get.column_text(0) != text)
        throw ValidationError(fmt::format(
            "study database {} already holds study \"{}\"; use a new database for a different study", path_,
            parse_study(get.column_text(0), path_).name));
      return;
    }
    Statement put(db_, path_, "INSERT INTO study_meta (key, value) VALUES ('study', ?), ('epoch_ms', ?)");
    put.text(1, text).text(2, std::to_string(now_ms())).step();
  });
}

bool StudyDb::has_study() const {
  Statement get(db_, path_, "SELECT 1 FROM study_meta WHERE key = 'study'");
  return get.step();
}

Study StudyDb::study() const {
  Statement get(db_, path_, "SELECT value FROM study_meta WHERE key = 'study'");
  if (!get.step()) throw FormatError(fmt::format("study database {}: no study is bound to it", path_));
  return parse_study(get.column_text(0), path_ + " (study_meta.study)");
}

int64_t StudyDb::epoch_ms() const {
  Statement get(db_, path_, "SELECT value FROM study_meta WHERE key = 'epoch_ms'");
  if (!get.step()) throw FormatError(fmt::format("study database {}: no study is bound to it", path_));
  const std::string text = get.column_text(0);
  try {
    size_t used = 0;
    const int64_t ms = std::stoll(text, &used);
    if (used == text.size() && ms >= 0) return ms;
  } catch (const std::logic_error&) {
  }
  throw FormatError(fmt::format("study database {}: study_meta epoch_ms is '{}', not milliseconds since 1970",
                                path_, text));
}

void StudyDb::add_participant(const ParticipantRow& row) {
  transaction([&] {
    Statement exists(db_, path_, "SELECT 1 FROM participants WHERE id = ?");
    exists.text(1, row.id);
    if (exists.step())
      throw ValidationError(fmt::format("study database {}: participant {} already exists", path_, row.id));
    Statement put(db_, path_,
                  "INSERT INTO participants (id, group_index, group_name, simulated, seed, created_ms, "
                  "finished_ms) VALUES (?, ?, ?, ?, ?, ?, NULL)");
    put.text(1, row.id).integer(2, row.group_index).text(3, row.group_name).integer(4, row.simulated);
    put.integer(5, int64_t(row.seed)).integer(6, row.created_ms).step();
  });
}

std::vector<ParticipantRow> StudyDb::participants() const {
  Statement s(db_, path_,
              "SELECT rowid, id, group_index, group_name, simulated, seed, created_ms, finished_ms FROM "
              "participants ORDER BY created_ms, rowid");
  std::vector<ParticipantRow> out;
  while (s.step()) {
    const std::string row = fmt::format("study database {}: participants row {}", path_, s.column_int(0));
    ParticipantRow r;
    r.id = s.checked_text(1, row);
    const std::string what = fmt::format("{} (participant {})", row, r.id);
    r.group_index = int(s.checked_int(2, what, 0, std::numeric_limits<int>::max()));
    r.group_name = s.checked_text(3, what);
    r.simulated = s.checked_int(4, what, 0, 1) != 0;
    r.seed = uint64_t(s.checked_int(5, what));
    r.created_ms = s.checked_int(6, what, 0);
    r.finished_ms = s.checked_optional_int(7, what, 0).value_or(-1);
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
  transaction([&] {
    Statement s(db_, path_, "UPDATE participants SET finished_ms = ? WHERE id = ? AND finished_ms IS NULL");
    s.integer(1, finished_ms).text(2, id).step();
  });
}

std::vector<size_t> StudyDb::group_counts(size_t groups) const {
  std::vector<size_t> counts(groups, 0);
  for (const ParticipantRow& r : participants())
    if (r.group_index >= 0 && size_t(r.group_index) < groups) ++counts[size_t(r.group_index)];
  return counts;
}

void StudyDb::start_task(const TaskRow& row) {
  transaction([&] {
    Statement s(
        db_, path_,
        "INSERT OR IGNORE INTO tasks (participant_id, task_index, kind, interface, label, started_ms) "
        "VALUES (?, ?, ?, ?, ?, ?)");
    s.text(1, row.participant_id).integer(2, row.task_index).text(3, to_string(row.kind));
    s.text(4, to_string(row.interface)).text(5, row.label).integer(6, row.started_ms).step();
  });
}

void StudyDb::end_task(const std::string& participant_id, int task_index, int64_t ended_ms,
                       const std::vector<double>& final_params, const std::vector<float>& final_latent,
                       int satisfied, bool timed_out) {
  transaction([&] {
    Statement s(
        db_, path_,
        "UPDATE tasks SET ended_ms = ?, final_params = ?, final_latent = ?, satisfied = ?, timed_out = ? "
        "WHERE participant_id = ? AND task_index = ? AND ended_ms IS NULL");
    s.integer(1, ended_ms)
        .text(2, nlohmann::json(final_params).dump())
        .text(3, nlohmann::json(final_latent).dump());
    if (satisfied < 0)
      s.null(4);
    else
      s.integer(4, satisfied);
    s.integer(5, timed_out).text(6, participant_id).integer(7, task_index).step();
    if (sqlite3_changes(db_) != 1)
      throw ValidationError(
          fmt::format("study database {}: participant {} task {} is not started or already ended", path_,
                      participant_id, task_index));
  });
}

std::vector<TaskRow> StudyDb::tasks() const {
  Statement s(
      db_, path_,
      "SELECT t.participant_id, t.task_index, t.kind, t.interface, t.label, t.started_ms, t.ended_ms, "
      "t.final_params, t.final_latent, t.satisfied, t.timed_out, p.id, t.rowid FROM tasks t LEFT JOIN "
      "participants p ON p.id = t.participant_id ORDER BY p.created_ms, p.rowid, t.task_index");
  std::vector<TaskRow> out;
  while (s.step()) {
    const std::string row = fmt::format("study database {}: tasks row {}", path_, s.column_int(12));
    TaskRow r;
    r.participant_id = s.checked_text(0, row);
    r.task_index = int(s.checked_int(1, row, 0, std::numeric_limits<int>::max()));
    const std::string what = fmt::format("{} (participant {} task {})", row, r.participant_id, r.task_index);
    if (s.checked_optional_text(11, what) != r.participant_id)
      throw FormatError(fmt::format("{}: no participant {} exists (an orphan task)", what, r.participant_id));
    r.kind = kind_column(s.checked_text(2, what), what);
    r.interface = interface_column(s.checked_text(3, what), what);
    r.label = s.checked_text(4, what);
    r.started_ms = s.checked_int(5, what, 0);
    if (const auto ended = s.checked_optional_int(6, what)) {
      if (*ended < r.started_ms)
        throw FormatError(fmt::format("{}: ended_ms {} is before started_ms {}", what, *ended, r.started_ms));
      r.ended_ms = *ended;
    }
    r.final_params =
        json_array<double>(s.checked_optional_text(7, what).value_or(""), what + " final_params", 0.0, 1.0);
    r.final_latent = json_array<float>(s.checked_optional_text(8, what).value_or(""), what + " final_latent",
                                       -std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
    r.satisfied = int(s.checked_optional_int(9, what, 0, 1).value_or(-1));
    r.timed_out = s.checked_int(10, what, 0, 1) != 0;
    out.push_back(std::move(r));
  }
  return out;
}

std::optional<TaskRow> StudyDb::task(const std::string& participant_id, int task_index) const {
  for (TaskRow& r : tasks())
    if (r.participant_id == participant_id && r.task_index == task_index) return r;
  return std::nullopt;
}

bool StudyDb::record(const Event& e) {
  bool inserted = false;
  transaction([&] {
    int64_t seq = e.participant_id.empty() && e.seq == kNextSeq ? -1 : e.seq;
    if (seq == kNextSeq) {
      Statement last(db_, path_,
                     "SELECT MAX(seq) FROM interactions WHERE participant_id = ? AND task_index = ?");
      last.text(1, e.participant_id).integer(2, e.task_index);
      seq = last.step() ? last.column_int(0, -1) + 1 : 0;
    }
    Statement s(db_, path_,
                "INSERT OR IGNORE INTO interactions (session_id, timestamp_ms, pane, action, latent, params, "
                "participant_id, task_index, seq) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)");
    s.text(1, e.session_id).integer(2, e.timestamp_ms).text(3, e.pane).text(4, e.action);
    s.text(5, nlohmann::json(e.latent).dump()).text(6, nlohmann::json(e.params).dump());
    if (e.participant_id.empty())
      s.null(7).null(8);
    else
      s.text(7, e.participant_id).integer(8, e.task_index);
    if (seq < 0)
      s.null(9);
    else
      s.integer(9, seq);
    s.step();
    inserted = sqlite3_changes(db_) == 1;
  });
  return inserted;
}

std::vector<Event> StudyDb::events() const {
  Statement s(
      db_, path_,
      "SELECT id, session_id, timestamp_ms, pane, action, latent, params, participant_id, task_index, seq "
      "FROM interactions ORDER BY id");
  std::vector<Event> out;
  while (s.step()) {
    Event e;
    e.id = s.checked_int(0, fmt::format("study database {}: interactions", path_));
    const std::string what = fmt::format("study database {}: interactions row {}", path_, e.id);
    e.session_id = s.checked_text(1, what);
    e.timestamp_ms = s.checked_int(2, what);
    e.pane = s.checked_text(3, what);
    e.action = s.checked_text(4, what);
    e.latent = json_array<float>(s.checked_text(5, what), what + " latent",
                                 -std::numeric_limits<float>::max(), std::numeric_limits<float>::max());
    e.params = json_array<double>(s.checked_text(6, what), what + " params", 0.0, 1.0);
    e.participant_id = s.checked_optional_text(7, what).value_or("");
    e.task_index = int(s.checked_optional_int(8, what, 0, std::numeric_limits<int>::max()).value_or(-1));
    e.seq = s.checked_optional_int(9, what, 0).value_or(-1);
    out.push_back(std::move(e));
  }
  return out;
}

int64_t StudyDb::next_seq(const std::string& participant_id, int task_index) const {
  Statement s(db_, path_, "SELECT MAX(seq) FROM interactions WHERE participant_id = ? AND task_index = ?");
  s.text(1, participant_id).integer(2, task_index);
  return s.step() ? s.column_int(0, -1) + 1 : 0;
}

void StudyDb::answer(const Answer& a) {
  transaction([&] {
    Statement s(
        db_, path_,
        "INSERT OR REPLACE INTO answers (participant_id, item_id, interface, value) VALUES (?, ?, ?, ?)");
    s.text(1, a.participant_id).text(2, a.item_id).text(3, a.interface).integer(4, a.value).step();
  });
}

std::vector<Answer> StudyDb::answers() const {
  Statement s(
      db_, path_,
      "SELECT a.participant_id, a.item_id, a.interface, a.value, p.id, a.rowid FROM answers a LEFT JOIN "
      "participants p ON p.id = a.participant_id ORDER BY p.created_ms, p.rowid, a.item_id, "
      "a.interface");
  std::vector<Answer> out;
  while (s.step()) {
    const std::string row = fmt::format("study database {}: answers row {}", path_, s.column_int(5));
    Answer a;
    a.participant_id = s.checked_text(0, row);
    a.item_id = s.checked_text(1, row);
    a.interface = s.checked_text(2, row);
    const std::string what = fmt::format("{} (participant {} item {})", row, a.participant_id, a.item_id);
    a.value = int(s.checked_int(3, what, std::numeric_limits<int>::min(), std::numeric_limits<int>::max()));
    if (s.checked_optional_text(4, what) != a.participant_id)
      throw FormatError(
          fmt::format("{}: no participant {} exists (an orphan answer)", what, a.participant_id));
    out.push_back(a);
  }
  return out;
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
