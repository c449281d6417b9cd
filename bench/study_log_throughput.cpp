// Logged study events per second with 1 and 8 writer processes, SQLite file vs PostgreSQL server, side by
// side in one run (docs/BENCHMARKS.md). Each writer is one seat: its own connection, one participant, one
// transaction per event with the next sequence number, as the explorer's StudyFlow::event writes them.
//   study_log_throughput --dir DIR --postgres postgresql://USER@HOST:PORT [--events N]
// (tests/support/pg_cluster run gives a throw-away server in PROCSPACE_PG_URI.)
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "procspace/storage/database.hpp"
#include "procspace/study/study_db.hpp"

namespace {

using namespace procspace;

struct Run {
  double seconds = 0.0;
  size_t written = 0;  // events in the store afterwards
  int failed = 0;  // writers that stopped at an error (SQLite: "database is locked" past the busy timeout)
};

// `writers` processes logging `events` events each into `location`, all started together.
Run run(const std::string& location, int writers, int events) {
  std::vector<std::string> ids;
  {
    study::StudyDb db(location);
    const study::Study s = study::default_study("containers");
    db.bind(s);
    for (int w = 0; w < writers; ++w) {
      study::ParticipantRow row;
      row.id = fmt::format("seat-{}", w);
      row.group_index = w % int(study::groups(s).size());
      row.group_name = study::groups(s)[size_t(row.group_index)].name;
      row.created_ms = study::now_ms();
      db.add_participant(row);
      ids.push_back(row.id);
    }
  }
  int go[2], ready[2];
  if (pipe(go) != 0 || pipe(ready) != 0) throw std::runtime_error("pipe");
  std::vector<pid_t> children;
  std::fflush(stdout);
  for (int w = 0; w < writers; ++w) {
    const pid_t child = fork();
    if (child == 0) {  // a writer: never returns, never flushes the parent's buffered output
      int i = -1;
      try {
        study::StudyDb db(location);
        char c = 0;
        if (write(ready[1], "r", 1) != 1 || read(go[0], &c, 1) != 1) _exit(3);
        study::Event e;
        e.session_id = ids[size_t(w)];
        e.participant_id = ids[size_t(w)];
        e.task_index = 0;
        e.pane = "navigation";
        e.seq = study::kNextSeq;
        e.params.assign(12, 0.5);
        e.latent.assign(3, 0.25f);
        for (i = 0; i < events; ++i) {
          e.timestamp_ms = study::now_ms();
          e.action = fmt::format("move {}", i % 6);
          if (!db.record(e)) _exit(2);
        }
      } catch (const std::exception& e) {
        fmt::print(stderr, "writer {} at event {}: {}\n", w, i, e.what());
        _exit(1);
      }
      _exit(0);
    }
    children.push_back(child);
  }
  for (int w = 0; w < writers; ++w) {
    char c = 0;
    if (read(ready[0], &c, 1) != 1) throw std::runtime_error("a writer did not start");
  }
  const auto start = std::chrono::steady_clock::now();
  const std::string bytes(size_t(writers), 'g');
  if (write(go[1], bytes.data(), bytes.size()) != ssize_t(bytes.size())) throw std::runtime_error("pipe");
  Run r;
  for (const pid_t child : children) {
    int status = 0;
    waitpid(child, &status, 0);
    r.failed += !WIFEXITED(status) || WEXITSTATUS(status) != 0;
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.written = study::StudyDb(location, study::DbAccess::kReadOnly).events().size();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Logged study events per second: SQLite vs PostgreSQL, 1 and 8 writers");
  std::string dir, postgres;
  int events = 500;
  app.add_option("--dir", dir, "folder for the SQLite files")->required();
  app.add_option("--postgres", postgres, "server base URI (databases are created on it)")->required();
  app.add_option("--events", events, "events per writer")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::filesystem::create_directories(dir);
    const auto admin = storage::open_database(postgres + "/postgres", storage::Access::kReadWrite, "server");
    fmt::print(
        "| store | writers | events | seconds | events/s | writers failed "
        "|\n|---|---:|---:|---:|---:|---:|\n");
    for (const int writers : {1, 8}) {
      for (const bool server : {false, true}) {
        std::string location;
        if (server) {
          const std::string name = fmt::format("bench_{}", writers);
          admin->exec_script("DROP DATABASE IF EXISTS " + name);
          admin->exec_script("CREATE DATABASE " + name);
          location = postgres + "/" + name;
        } else {
          location = fmt::format("{}/bench_{}.sqlite", dir, writers);
          for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(location + suffix);
        }
        const Run r = run(location, writers, events);
        fmt::print("| {} | {} | {} | {:.2f} | {:.0f} | {} |\n",
                   server ? "PostgreSQL 15" : "SQLite (WAL, FULL)", writers, r.written, r.seconds,
                   double(r.written) / r.seconds, r.failed);
      }
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "study_log_throughput: {}\n", e.what());
    return 2;
  }
  return 0;
}
