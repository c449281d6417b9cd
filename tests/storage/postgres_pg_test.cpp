// The PostgreSQL engine of storage::Database and the landmark store on it, against the fixture's server.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <set>

#include "postgres.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"
#include "procspace/sampling/kde/map_session.hpp"
#include "storage_test_util.hpp"

namespace procspace::storage {
namespace {

using procspace::testing::fresh_pg_database;

using testing::message_of;

TEST(Postgres, ParametersTypesAndTransactionsBehaveAsOnSqlite) {
  PROCSPACE_REQUIRE_POSTGRES();
  const std::string uri = fresh_pg_database("engine");
  const auto db = open_database(uri, Access::kReadWrite, "test store");
  EXPECT_EQ(db->engine(), Engine::kPostgres);
  db->exec_script(schema(Engine::kPostgres,
                         "CREATE TABLE t (id INTEGER PRIMARY KEY AUTOINCREMENT, n INTEGER, "
                         "x REAL, s TEXT)"));
  EXPECT_EQ(db->tables(), std::set<std::string>{"t"});
  EXPECT_EQ(db->columns("t"), (std::set<std::string>{"id", "n", "x", "s"}));
  const Result id = db->query("INSERT INTO t (n, x, s) VALUES (?, ?, ?) RETURNING id",
                              {int64_t(-7), 0.1, std::string("it's ?")});
  EXPECT_EQ(checked_int(id.at(0, 0), "t"), 1);
  EXPECT_EQ(db->execute("INSERT INTO t (n, x, s) VALUES (?, ?, ?)", {Value(), Value(), Value()}), 1);
  EXPECT_THROW(db->transaction([&] {
    db->execute("INSERT INTO t (n) VALUES (?)", {int64_t(3)});
    throw ValidationError("no");
  }),
               ValidationError);
  const std::string msg = message_of<IoError>([&] {
    db->transaction([&] {
      db->execute("INSERT INTO t (n) VALUES (4)");
      db->execute("INSERT INTO missing VALUES (5)");
    });
  });
  EXPECT_NE(msg.find("test store: ERROR:  relation \"missing\" does not exist"), std::string::npos) << msg;
  const Result r = db->query("SELECT n, x, s FROM t WHERE s = 'it''s ?' OR s IS NULL ORDER BY id");
  ASSERT_EQ(r.size(), 2u);  // neither rolled-back row
  EXPECT_EQ(checked_int(r.at(0, 0), "row 1"), -7);
  EXPECT_EQ(checked_real(r.at(0, 1), "row 1"), 0.1);
  EXPECT_EQ(checked_text(r.at(0, 2), "row 1"), "it's ?");
  EXPECT_EQ(checked_optional_int(r.at(1, 0), "row 2"), std::nullopt);
  const auto reader = open_database(uri, Access::kReadOnly, "reader");
  EXPECT_NE(message_of<IoError>([&] {
              reader->exec_script("CREATE TABLE u (x INTEGER)");
            }).find("read-only transaction"),
            std::string::npos);
}

TEST(Postgres, AHeldKeyIsHeldByOneConnectionUntilReleased) {
  PROCSPACE_REQUIRE_POSTGRES();
  const std::string uri = fresh_pg_database("hold");
  const auto a = open_database(uri, Access::kReadWrite, "a");
  const auto b = open_database(uri, Access::kReadWrite, "b");
  EXPECT_TRUE(a->try_hold("seat 1"));
  EXPECT_TRUE(a->try_hold("seat 1"));
  EXPECT_FALSE(b->try_hold("seat 1"));
  EXPECT_TRUE(b->try_hold("seat 2"));
  a->release("seat 1");
  EXPECT_TRUE(b->try_hold("seat 1"));
}

// Two processes add landmarks at once (the community map of Talton et al. 2008): each sees the other's
// after a refresh (a new map session over the store), none is lost, the presets are seeded once.
TEST(PostgresLandmarks, TwoProcessesAddingAtOnceEachSeeTheOthersAfterARefresh) {
  PROCSPACE_REQUIRE_POSTGRES();
  const std::string uri = fresh_pg_database("landmarks");
  const ProceduralModel& m = model("containers");
  constexpr int kEach = 15;
  int go[2], done[2], next[2];
  ASSERT_EQ(pipe(go), 0);
  ASSERT_EQ(pipe(done), 0);
  ASSERT_EQ(pipe(next), 0);
  std::vector<pid_t> children;
  for (int p = 0; p < 2; ++p) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      int code = 1;
      try {
        kde::LandmarkStore store(uri);
        char c = 0;
        if (read(go[0], &c, 1) != 1) _exit(4);
        store.seed_presets(m);
        std::set<int64_t> mine;
        for (int i = 0; i < kEach; ++i) {
          mine.insert(store.add(m, m.random(uint64_t(100 * p + i)), kde::LandmarkSource::kUser));
          store.list(m);  // reads between the writes
        }
        if (write(done[1], "d", 1) != 1 || read(next[0], &c, 1) != 1) _exit(4);
        const auto session = kde::MapSession::open(store, m);
        const size_t expected = m.presets().size() + 2 * kEach;
        size_t others = 0;
        for (const kde::StoredLandmark& l : store.list(m))
          others += l.source == kde::LandmarkSource::kUser && !mine.contains(l.id);
        code = session->map().permanent_count() == expected && others == size_t(kEach) ? 0 : 3;
      } catch (const std::exception& e) {
        fprintf(stderr, "child: %s\n", e.what());
        code = 2;
      }
      _exit(code);
    }
    children.push_back(child);
  }
  ASSERT_EQ(write(go[1], "gg", 2), 2);  // both start adding at once
  char c[2];
  ASSERT_EQ(read(done[0], c, 1), 1);
  ASSERT_EQ(read(done[0], c + 1, 1), 1);
  ASSERT_EQ(write(next[1], "nn", 2), 2);  // both finished adding: now each refreshes
  for (const pid_t child : children) {
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
        << "a process did not see the other's landmarks";
  }
  const kde::LandmarkStore store(uri, kde::StoreAccess::kReadOnly);
  EXPECT_EQ(store.count(m.name()), m.presets().size() + 2 * kEach);
}

}  // namespace
}  // namespace procspace::storage
