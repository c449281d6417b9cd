// A study on a PostgreSQL server with many seats: slots claimed once under a race, 8 simulating processes
// giving SQLite's report, killed seats resuming, a server restart, migrate and export.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include "postgres.hpp"
#include "procspace/models/error.hpp"
#include "procspace/study/report.hpp"
#include "study_test_util.hpp"

namespace procspace::study {
namespace {

namespace fs = std::filesystem;
using procspace::testing::fresh_pg_database;
using testing::event_keys;
using testing::EventKey;
using testing::fast_options;
using testing::fresh_db;
using testing::shipped_bundle;
using testing::small_study;

constexpr size_t kSeats = 8;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The report's files that do not hold absolute times (tasks.csv has start and end in ms since 1970).
void expect_same_report(const StudyDb& expected, const StudyDb& actual, const std::string& name) {
  ReportOptions options;
  options.features = false;
  const std::string a = fresh_db(name + "_expected"), b = fresh_db(name + "_actual");
  write_report(expected, a, options);
  write_report(actual, b, options);
  for (const char* file : {"summary.md", "summary.csv", "questionnaire.csv", "times.csv", "likert.csv"}) {
    ASSERT_TRUE(fs::exists(fs::path(a) / file)) << file;
    EXPECT_EQ(slurp(fs::path(a) / file), slurp(fs::path(b) / file)) << file;
  }
}

// Runs in n forked processes: setup(i) (opening a store, binding the study), then, all at once after every
// setup, the body it returns. Returns the exit codes (-signal for a killed process).
std::vector<int> in_processes(size_t n, const std::function<std::function<int()>(size_t)>& setup) {
  int go[2], ready[2];
  EXPECT_EQ(pipe(go), 0);
  EXPECT_EQ(pipe(ready), 0);
  std::vector<pid_t> children;
  for (size_t i = 0; i < n; ++i) {
    const pid_t child = fork();
    if (child == 0) {
      close(go[1]);
      int code = 100;
      try {
        const std::function<int()> body = setup(i);
        char c = 0;
        if (write(ready[1], "r", 1) == 1 && read(go[0], &c, 1) == 1) code = body();
      } catch (const std::exception& e) {
        fprintf(stderr, "process %zu: %s\n", i, e.what());
        code = 101;
      }
      _exit(code);
    }
    children.push_back(child);
  }
  close(go[0]);
  close(ready[1]);
  for (size_t i = 0; i < n; ++i) {
    char c = 0;
    if (read(ready[0], &c, 1) != 1) break;  // a process failed its setup
  }
  const std::string bytes(n, 'g');
  EXPECT_EQ(write(go[1], bytes.data(), n), ssize_t(n));
  close(go[1]);
  close(ready[0]);
  std::vector<int> codes;
  for (const pid_t child : children) {
    int status = 0;
    EXPECT_EQ(waitpid(child, &status, 0), child);
    codes.push_back(WIFSIGNALED(status) ? -WTERMSIG(status) : WEXITSTATUS(status));
  }
  return codes;
}

// The server lets go of a killed process's seat when it notices the closed connection: wait for that.
void wait_until_no_seat_is_held(const std::string& uri) {
  const auto db = storage::open_database(uri, storage::Access::kReadOnly, "test");
  for (int i = 0; i < 200; ++i) {
    const storage::Result r = db->query("SELECT COUNT(*) FROM pg_locks WHERE locktype = 'advisory'");
    if (storage::checked_int(r.at(0, 0), "pg_locks") == 0) return;
    usleep(50 * 1000);
  }
  ADD_FAILURE() << "seats still held 10 s after their processes ended";
}

class PostgresStudy : public ::testing::Test {
 protected:
  // The same seeds simulated by one process on SQLite.
  static void SetUpTestSuite() {
    reference_ = fresh_db("pg_reference.sqlite");
    StudyDb db(reference_);
    simulate_study(db, small_study(), shipped_bundle(), kSeats, fast_options());
  }
  void SetUp() override { PROCSPACE_REQUIRE_POSTGRES(); }
  static std::string reference_;
};
std::string PostgresStudy::reference_;

TEST_F(PostgresStudy, EightSeatsRacingNeverGetOneGroupSlotTwice) {
  const std::string uri = fresh_pg_database("race");
  const std::vector<Group> all = groups(small_study());
  const std::vector<int> codes = in_processes(kSeats, [&](size_t) {
    auto db = std::make_shared<StudyDb>(uri);
    db->bind(small_study());
    return [&, db] {  // as StudyFlow claims a new participant
      const auto row =
          db->claim_participant([&](const std::vector<ParticipantRow>& existing, ParticipantRow& r) {
            r.id = new_participant_id();
            r.group_index = int(assign_group(group_counts(existing, all.size())));
            r.group_name = all[size_t(r.group_index)].name;
            r.created_ms = now_ms();
            return true;
          });
      return row ? 0 : 1;
    };
  });
  for (const int code : codes) EXPECT_EQ(code, 0);
  const StudyDb db(uri, DbAccess::kReadOnly);
  const std::vector<ParticipantRow> rows = db.participants();
  ASSERT_EQ(rows.size(), kSeats);
  // The slots one seat after another would give: group k's j-th member exactly once.
  std::vector<size_t> sequential(all.size(), 0);
  for (size_t i = 0; i < kSeats; ++i) ++sequential[assign_group(sequential)];
  EXPECT_EQ(db.group_counts(all.size()), sequential);
  std::set<std::string> ids;
  for (const ParticipantRow& r : rows) ids.insert(r.id);
  EXPECT_EQ(ids.size(), kSeats);
}

TEST_F(PostgresStudy, EightProcessesSimulatingAtOnceGiveSqlitesReport) {
  const std::string uri = fresh_pg_database("eight");
  const std::vector<int> added = in_processes(kSeats, [&](size_t) {
    auto db = std::make_shared<StudyDb>(uri);
    return [&, db] {
      return int(
          simulate_study(*db, small_study(), shipped_bundle(), kSeats, fast_options()).participants_added);
    };
  });
  int total = 0, busy = 0;
  for (const int a : added) {
    EXPECT_GE(a, 0);
    total += a;
    busy += a > 0;
  }
  EXPECT_EQ(total, int(kSeats)) << "each participant claimed once";
  EXPECT_GE(busy, 2) << "the processes ran participants side by side";
  const StudyDb reference(reference_, DbAccess::kReadOnly), db(uri, DbAccess::kReadOnly);
  check_rows(db, db.study());
  EXPECT_EQ(event_keys(db), event_keys(reference));
  expect_same_report(reference, db, "eight");
}

TEST_F(PostgresStudy, SeatsKilledMidRunResumeWithNothingLostOrDoubled) {
  const std::string uri = fresh_pg_database("killed");
  const std::vector<int> first = in_processes(kSeats, [&](size_t i) {
    auto db = std::make_shared<StudyDb>(uri);
    return [&, i, db] {
      SimulationOptions options = fast_options();
      if (i < 2)
        options.on_event = [](int64_t written) {
          if (written == 30) raise(SIGKILL);  // no destructor, no rollback, no goodbye to the server
        };
      const SimulationSummary s = simulate_study(*db, small_study(), shipped_bundle(), kSeats, options);
      return int(s.participants_resumed * 10 + s.participants_added);
    };
  });
  // Seats 0 and 1 die at their 30th event. Under a slow run (ASan) the other seats may have claimed every
  // participant before one of them wrote 30 events; it then finishes normally, so 1 or 2 seats die.
  const int killed = static_cast<int>(std::count(first.begin(), first.end(), -SIGKILL));
  EXPECT_GE(killed, 1);
  EXPECT_LE(killed, 2);
  // A killed seat's participant is free again when its connection drops, so a process still running may
  // resume it at once; the rest are left unfinished for the second run.
  int resumed_early = 0;
  for (const int r : first)
    if (r >= 0) resumed_early += r / 10;
  {
    const StudyDb db(uri, DbAccess::kReadOnly);
    int unfinished = 0;
    for (const ParticipantRow& p : db.participants()) unfinished += p.finished_ms < 0;
    EXPECT_EQ(unfinished + resumed_early, killed);
  }
  wait_until_no_seat_is_held(uri);
  const std::vector<int> resumed = in_processes(2, [&](size_t) {
    auto db = std::make_shared<StudyDb>(uri);
    return [&, db] {
      const SimulationSummary s =
          simulate_study(*db, small_study(), shipped_bundle(), kSeats, fast_options());
      return int(s.participants_resumed * 10 + s.participants_added);
    };
  });
  EXPECT_EQ(resumed[0] + resumed[1] + 10 * resumed_early, 10 * killed)
      << "the killed participants resumed once each, none added";
  const StudyDb reference(reference_, DbAccess::kReadOnly), db(uri, DbAccess::kReadOnly);
  check_rows(db, db.study());
  EXPECT_EQ(event_keys(db), event_keys(reference));
  expect_same_report(reference, db, "killed");
}

TEST_F(PostgresStudy, AServerRestartMidStudyIsAClearErrorAndTheSeatResumesWhenItIsBack) {
  const std::string uri = fresh_pg_database("restart");
  StudyDb db(uri);
  SimulationOptions options = fast_options();
  bool paused = false;
  options.on_event = [&](int64_t written) {
    if (written == 40 && !paused) {
      paused = true;
      procspace::testing::pg_server("pause");
    }
  };
  std::string message;
  try {
    simulate_study(db, small_study(), shipped_bundle(), 2, options);
  } catch (const IoError& e) {
    message = e.what();
  }
  EXPECT_TRUE(paused);
  EXPECT_NE(message.find("study database " + uri + ": lost the connection to the PostgreSQL server"),
            std::string::npos)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  // While it is away, every call says so; nothing is written.
  const std::string away = [&] {
    try {
      db.participants();
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(away.find("cannot connect to the PostgreSQL server"), std::string::npos) << away;
  procspace::testing::pg_server("resume");
  // The same seat (same StudyDb, its participant still held) carries on.
  const SimulationSummary s = simulate_study(db, small_study(), shipped_bundle(), 2, fast_options());
  EXPECT_EQ(s.participants_resumed, 1u);
  EXPECT_EQ(s.participants_added, 1u);
  const StudyDb reference(reference_, DbAccess::kReadOnly);
  std::vector<EventKey> expected;
  for (const EventKey& k : event_keys(reference))
    if (std::get<0>(k) == "sim-0001" || std::get<0>(k) == "sim-0002") expected.push_back(k);
  EXPECT_EQ(event_keys(db), expected);
}

TEST_F(PostgresStudy, MigrateCopiesASqliteStudyThatReportsAndExportsTheSame) {
  const std::string uri = fresh_pg_database("migrate");
  const StudyDb source(reference_, DbAccess::kReadOnly);
  {
    StudyDb target(uri);
    target.copy_from(source);
    EXPECT_THROW(target.copy_from(source), ValidationError);  // never into a study
  }
  const StudyDb copy(uri, DbAccess::kReadOnly);
  const std::string a = fresh_db("export_sqlite.csv"), b = fresh_db("export_pg.csv");
  EXPECT_GT(export_events_csv(source, a), 100u);
  export_events_csv(copy, b);
  EXPECT_EQ(slurp(a), slurp(b));
  expect_same_report(source, copy, "migrate");
  ReportOptions options;
  options.features = false;
  const std::string ra = fresh_db("migrate_tasks_a"), rb = fresh_db("migrate_tasks_b");
  write_report(source, ra, options);
  write_report(copy, rb, options);
  EXPECT_EQ(slurp(fs::path(ra) / "tasks.csv"), slurp(fs::path(rb) / "tasks.csv"));  // the same epoch too
  // And back: a PostgreSQL study into a new SQLite file.
  const std::string back = fresh_db("migrated_back.sqlite");
  StudyDb(back).copy_from(copy);
  const StudyDb round_trip(back, DbAccess::kReadOnly);
  const std::string c = fresh_db("export_back.csv");
  export_events_csv(round_trip, c);
  EXPECT_EQ(slurp(a), slurp(c));
}

// `procspace study migrate / export / report` with a URI: the same output as from the file, one-line errors.
TEST_F(PostgresStudy, TheCliTakesAUriBesideAFile) {
  const std::string uri = fresh_pg_database("cli");
  const std::string bin = std::string(PROCSPACE_BINARY_DIR) + "/bin/procspace";
  const std::string out = fresh_db("cli_out.txt");
  const auto run = [&](const std::string& args) {
    const int status = std::system((bin + " " + args + " >" + out + " 2>&1").c_str());
    return std::make_pair(WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out));
  };
  auto [code, text] = run("study migrate " + reference_ + " " + uri);
  EXPECT_EQ(code, 0) << text;
  EXPECT_NE(text.find(" -> " + uri + ": 8 participants"), std::string::npos) << text;
  const std::string a = fresh_db("cli_file.csv"), b = fresh_db("cli_uri.csv");
  EXPECT_EQ(run("study export " + reference_ + " --out " + a).first, 0);
  std::tie(code, text) = run("study export " + uri + " --out " + b);
  EXPECT_EQ(code, 0) << text;
  EXPECT_EQ(slurp(a), slurp(b));
  const std::string report = fresh_db("cli_report");
  std::tie(code, text) = run("study report " + uri + " --no-features --out " + report);
  EXPECT_EQ(code, 0) << text;
  EXPECT_TRUE(fs::exists(fs::path(report) / "summary.md"));
  std::tie(code, text) = run("study migrate " + reference_ + " " + uri);
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("already holds a study"), std::string::npos) << text;
  std::tie(code, text) = run("study export postgresql://procspace:secret@127.0.0.1:1/none --out " + b);
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("study database postgresql://procspace:***@127.0.0.1:1/none: cannot connect"),
            std::string::npos)
      << text;
  EXPECT_EQ(text.find("secret"), std::string::npos) << text;
}

}  // namespace
}  // namespace procspace::study
