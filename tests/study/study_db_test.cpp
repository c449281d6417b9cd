// Study databases opened by readers (report, export): read-only, never migrated, foreign files refused
// untouched, and edited rows refused with an error naming the row (issue 16).
#include "procspace/study/study_db.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/study/report.hpp"
#include "study_test_util.hpp"

namespace procspace::study {
namespace {

namespace fs = std::filesystem;
using testing::fast_options;
using testing::fresh_db;
using testing::shipped_bundle;
using testing::small_study;

void raw_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db) << sql;
  sqlite3_close(db);
}

std::string bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

ReportOptions no_features() {
  ReportOptions o;
  o.features = false;
  return o;
}

// One simulated study (2 participants) made once; each test works on a copy.
class StudyDbFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    reference_ = new std::string(fresh_db("reference.sqlite"));
    StudyDb db(*reference_);
    simulate_study(db, small_study(), shipped_bundle(), 2, fast_options());
  }
  static void TearDownTestSuite() { delete reference_; }
  static std::string copy(const std::string& name) {
    const std::string path = fresh_db(name);
    fs::copy_file(*reference_, path);
    return path;
  }
  static std::string* reference_;
};
std::string* StudyDbFiles::reference_ = nullptr;

// A read-only SQLite reader of a WAL database may create the -wal / -shm sidecars (SQLite's own, the next
// writer removes them), but it writes nothing into them.
void expect_no_journal_content(const std::string& path) {
  if (fs::exists(path + "-wal")) {
    EXPECT_EQ(fs::file_size(path + "-wal"), 0u);
  }
}

// Opens `path` as a reader does and runs the report; expects a FormatError naming every needle, and the
// file byte-identical afterwards.
void expect_report_refused(const std::string& path, const std::vector<std::string>& needles) {
  const std::string before = bytes(path);
  try {
    const StudyDb db(path, DbAccess::kReadOnly);
    compute_report(db, no_features());
    ADD_FAILURE() << "report ran; expected an error naming " << needles.front();
  } catch (const FormatError& e) {
    for (const std::string& needle : needles)
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_EQ(bytes(path), before);
  expect_no_journal_content(path);
}

TEST_F(StudyDbFiles, AGoodDatabaseIsReadWithoutChangingIt) {
  const std::string path = copy("good.sqlite");
  const std::string before = bytes(path);
  {
    const StudyDb db(path, DbAccess::kReadOnly);
    EXPECT_EQ(compute_report(db, no_features()).simulated, 2u);
    EXPECT_GT(export_events_csv(db, path + ".csv"), 0u);
  }
  EXPECT_EQ(bytes(path), before);
  expect_no_journal_content(path);
}

TEST(StudyDbForeignFiles, AreRefusedAndLeftUntouched) {
  const std::string path = fresh_db("unrelated.sqlite");
  raw_sql(path,
          "CREATE TABLE photos (id INTEGER PRIMARY KEY, title TEXT); INSERT INTO photos VALUES (1, 'x');");
  for (const DbAccess access : {DbAccess::kReadOnly, DbAccess::kReadWrite}) {
    const std::string before = bytes(path);
    try {
      StudyDb db(path, access);
      ADD_FAILURE() << "an unrelated database opened as a study database";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("not a study database"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("photos"), std::string::npos) << e.what();
    }
    EXPECT_EQ(bytes(path), before);
  }
  write_file_atomically(path, std::string(8192, 'g'));  // garbage
  for (const DbAccess access : {DbAccess::kReadOnly, DbAccess::kReadWrite}) {
    EXPECT_THROW(StudyDb db(path, access), FormatError);
    EXPECT_EQ(bytes(path), std::string(8192, 'g'));
  }
  write_file_atomically(path, "");  // empty: a reader finds no study in it and writes none
  EXPECT_THROW(StudyDb db(path, DbAccess::kReadOnly), FormatError);
  EXPECT_EQ(fs::file_size(path), 0u);
  fs::remove(path);
  EXPECT_THROW(StudyDb db(path, DbAccess::kReadOnly), IoError);
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(StudyDbFiles, ADroppedTableIsNotRecreatedByAReader) {
  const std::string path = copy("dropped.sqlite");
  raw_sql(path, "DROP TABLE answers");
  expect_report_refused(path, {"answers table is missing"});
}

TEST_F(StudyDbFiles, EditedRowsAreRefusedNamingTheRow) {
  const std::string first_task = "(SELECT min(rowid) FROM tasks)";
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases{
      {"UPDATE answers SET value = 1000 WHERE rowid = (SELECT min(rowid) FROM answers)",
       {"answer of participant", "value 1000 is outside the Likert scale"}},
      {"UPDATE tasks SET ended_ms = started_ms - 1 WHERE rowid = " + first_task,
       {"tasks row", "is before started_ms"}},
      {"UPDATE tasks SET started_ms = 'yesterday' WHERE rowid = " + first_task,
       {"tasks row", "started_ms is 'yesterday', not an integer"}},
      {"UPDATE participants SET group_index = 99 WHERE rowid = 1", {"participant", "group_index 99"}},
      {"INSERT INTO tasks (participant_id, task_index, kind, interface, label, started_ms) VALUES ('ghost', "
       "0, "
       "'design', 'sliders', '#1', 0)",
       {"tasks row", "no participant ghost exists"}},
      {"UPDATE tasks SET final_params = '[5.0]' WHERE rowid = " + first_task,
       {"tasks row", "is 5, outside [0, 1]"}},
      {"UPDATE tasks SET final_params = '[0.5, 0.5]' WHERE rowid = " + first_task,
       {"final_params has 2 values"}},
      {"UPDATE tasks SET kind = 'destroy' WHERE rowid = " + first_task, {"tasks row", "unknown task kind"}},
      {"UPDATE interactions SET params = '[0.5, 7]' WHERE id = (SELECT min(id) FROM interactions)",
       {"interactions row", "is 7, outside [0, 1]"}},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].first);
    const std::string path = copy("edited" + std::to_string(i) + ".sqlite");
    raw_sql(path, cases[i].first);
    expect_report_refused(path, cases[i].second);
  }
}

TEST_F(StudyDbFiles, ExportChecksTheRowsToo) {
  const std::string path = copy("export.sqlite");
  raw_sql(path, "UPDATE participants SET group_index = 99 WHERE rowid = 1");
  const StudyDb db(path, DbAccess::kReadOnly);
  EXPECT_THROW(export_events_csv(db, path + ".csv"), FormatError);
  EXPECT_FALSE(fs::exists(path + ".csv"));
}

TEST(RandomId, HexDigitsOfTheAskedLengthAndFresh) {
  for (int n : {1, 12, 16}) {
    const std::string id = random_id(n);
    EXPECT_EQ(id.size(), size_t(n));
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
  }
  EXPECT_NE(random_id(16), random_id(16));
  EXPECT_EQ(new_participant_id().size(), 12u);
  EXPECT_THROW(random_id(0), Error);
  EXPECT_THROW(random_id(17), Error);
}

}  // namespace
}  // namespace procspace::study
