// The study database (an SQLite file in WAL mode, or a PostgreSQL server for many seats; one transaction per
// write): participants, tasks (start, end, final model, satisfaction), Likert answers, and every action in
// `interactions`, the explorer's interaction log table, so a study and its log are one store. Schema version
// in study_meta.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "procspace/study/study.hpp"

namespace procspace::storage {
class Database;
}

namespace procspace::study {

inline constexpr int kStudyDbVersion = 1;
inline constexpr int64_t kNextSeq = -2;  // Event::seq: numbered by the database

// One row of `interactions`. Rows the explorer logs outside a study have no participant (task_index -1).
struct Event {
  int64_t id = 0;  // insertion order
  std::string session_id;
  int64_t timestamp_ms = 0;  // ms since the Unix epoch (simulated participants: simulated clock)
  std::string pane;          // "navigation", "map", "sliders", "study", ...
  std::string action;        // e.g. "move +x", "pick icon", "slider body.height", "done"
  std::vector<float> latent;
  std::vector<double> params;  // normalized [0,1], spec order
  std::string participant_id;  // empty outside a study
  int task_index = -1;
  // Per (participant, task) sequence number, unique, so a replay adds no duplicate. -1: none (outside a
  // study); kNextSeq: one more than the largest so far, taken in the insert's transaction.
  int64_t seq = -1;
};

struct ParticipantRow {
  std::string id;  // anonymous, random (simulated: "sim-0001", ...)
  int group_index = 0;
  std::string group_name;
  bool simulated = false;
  uint64_t seed = 0;  // simulated participants' seed
  int64_t created_ms = 0;
  int64_t finished_ms = -1;  // -1: the questionnaire is not done
};

struct TaskRow {
  std::string participant_id;
  int task_index = 0;
  TaskKind kind = TaskKind::kDesign;
  Interface interface = Interface::kNavigation;
  std::string label;  // neutral name shown to the participant: "#1", "#2"
  int64_t started_ms = 0;
  int64_t ended_ms = -1;             // -1: unfinished
  std::vector<double> final_params;  // normalized; empty while unfinished
  std::vector<float> final_latent;   // empty for the sliders / map or while unfinished
  int satisfied = -1;                // replicate tasks: 1 yes, 0 no, -1 not asked
  bool timed_out = false;
  double minutes() const { return ended_ms < 0 ? -1.0 : double(ended_ms - started_ms) / 60000.0; }
};

struct Answer {
  std::string participant_id;
  std::string item_id;
  std::string interface;  // "" for an item asked once
  int value = 0;          // 1 .. scale
};

// kReadOnly: for commands that only read (report, export): nothing is created or migrated, and the store
// must already be a study database.
enum class DbAccess { kReadWrite, kReadOnly };

class StudyDb {
 public:
  // `location`: an SQLite file, or a postgresql:// URI (storage::open_database). kReadWrite opens or
  // creates the file (WAL) or the server's tables; an existing interaction log gains the study columns. A
  // file that is not a study database (another SQLite database, garbage) is a FormatError that says so, and
  // is left untouched. Throws IoError naming the store and the engine's message ("database is locked",
  // "connection refused"), FormatError for a newer schema version. Every method throws IoError for an
  // engine failure; after a lost server connection the next call connects again.
  explicit StudyDb(const std::string& location, DbAccess access = DbAccess::kReadWrite);
  ~StudyDb();
  StudyDb(const StudyDb&) = delete;
  StudyDb& operator=(const StudyDb&) = delete;
  const std::string& path() const { return path_; }  // the location, a URI's password shown as ***

  // The study this database runs. bind() stores it on first use; later it must be the same study (same
  // JSON), else ValidationError. study() throws FormatError when none is bound.
  void bind(const Study& study);
  bool has_study() const;
  Study study() const;
  int64_t epoch_ms() const;  // when the study was bound: the simulated clock starts there

  void add_participant(const ParticipantRow& row);  // throws ValidationError for a duplicate id
  // Claims a new participant slot: in one transaction that no other claim interleaves, fill(existing, row)
  // completes row from the participants already there (its id, its group by assign_group, ...) or returns
  // false to claim none; the row is inserted and held (hold()). N seats claiming at once get N slots,
  // never one twice. Throws ValidationError for a duplicate id.
  using ClaimFill = std::function<bool(const std::vector<ParticipantRow>& existing, ParticipantRow& row)>;
  std::optional<ParticipantRow> claim_participant(const ClaimFill& fill);
  // Holds the participant's seat for this process until it ends (or its server connection is lost for
  // good): false when another process runs that participant. PostgreSQL only; on SQLite always true.
  bool hold(const std::string& participant_id);
  // The readers below check every row (SQLite types, known kinds and interfaces, end >= start, params in
  // [0,1], no task, answer or event of a participant that does not exist) and throw FormatError naming the
  // table and row.
  std::vector<ParticipantRow> participants() const;
  std::optional<ParticipantRow> participant(const std::string& id) const;
  void finish_participant(const std::string& id, int64_t finished_ms);
  std::vector<size_t> group_counts(size_t groups) const;

  // Inserts the task's start; if it was already started (a resume) the first start is kept.
  void start_task(const TaskRow& row);
  void end_task(const std::string& participant_id, int task_index, int64_t ended_ms,
                const std::vector<double>& final_params, const std::vector<float>& final_latent,
                int satisfied, bool timed_out);
  std::vector<TaskRow> tasks() const;  // ordered by participant creation, then task index
  std::optional<TaskRow> task(const std::string& participant_id, int task_index) const;

  // Inserts one row; returns false (and writes nothing) when (participant, task, seq) is already there.
  // A kNextSeq event without a participant is stored with no seq.
  bool record(const Event& event);
  std::vector<Event> events() const;                                          // insertion order
  int64_t next_seq(const std::string& participant_id, int task_index) const;  // 1 + the largest seq, or 0

  void answer(const Answer& answer);  // insert or replace
  std::vector<Answer> answers() const;

  // Copies every row of `source` (a study database of either engine, checked with check_rows first) into
  // this one, which must hold no study yet, in one transaction: the same study, epoch, participants,
  // tasks, answers and events with their ids, so report and export read the same. Throws ValidationError
  // when this database already holds a study or participants.
  void copy_from(const StudyDb& source);

 private:
  void insert_participant(const ParticipantRow& row);

  std::string path_;
  std::unique_ptr<storage::Database> db_;
};

// How many of the participants are in each of `groups` groups (assign_group's input).
std::vector<size_t> group_counts(const std::vector<ParticipantRow>& participants, size_t groups);

// Checks the rows against the study they belong to: group indices and names, task indices and kinds,
// interfaces, Likert items and values within the scale, params of the model's length. Throws FormatError
// naming the table and row. Readers of a study database call it before using the rows.
void check_rows(const StudyDb& db, const Study& study);

// Where a participant continues: the first task without an end, or tasks.size() when only the
// questionnaire is left (done when the participant is finished).
size_t resume_task(const Study& study, const StudyDb& db, const std::string& participant_id);

// hex_digits (1 to 16) random hex digits, seeded from the system's entropy and the clock: the one
// generator of participant and session ids, never derived from anything personal.
std::string random_id(int hex_digits);
// A fresh anonymous participant id: random_id(12).
std::string new_participant_id();
// Milliseconds since the Unix epoch.
int64_t now_ms();

}  // namespace procspace::study
