// The SQLite engine of storage::Database: SQLite's reason on failure as the right procspace error,
// all-or-nothing transactions, typed reads that name the row and column.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "procspace/models/error.hpp"
#include "procspace/storage/database.hpp"
#include "storage_test_util.hpp"

namespace procspace::storage {
namespace {

namespace fs = std::filesystem;

std::string temp_db(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("procspace_storage_" + name + "_" + std::to_string(::getpid()) + ".sqlite");
  fs::remove(p);
  return p.string();
}

using testing::message_of;

TEST(Sqlite, AMissingFileOpenedReadOnlyIsAnIoErrorAndIsNotCreated) {
  const std::string path = temp_db("missing");
  const std::string msg =
      message_of<IoError>([&] { open_database(path, Access::kReadOnly, "test db " + path); });
  EXPECT_NE(msg.find("test db " + path + ": cannot open: unable to open database file"), std::string::npos)
      << msg;
  EXPECT_FALSE(fs::exists(path));
}

TEST(Sqlite, GarbageIsAFormatErrorAndIsLeftUntouched) {
  const std::string path = temp_db("garbage");
  std::ofstream(path, std::ios::binary) << std::string(4096, 'x');
  for (const Access access : {Access::kReadOnly, Access::kReadWrite}) {
    const auto db = open_database(path, access, "test db");
    const std::string msg = message_of<FormatError>([&] { db->tables(); });
    EXPECT_NE(msg.find("test db: file is not a database"), std::string::npos) << msg;
  }
  EXPECT_EQ(fs::file_size(path), 4096u);
  fs::remove(path);
}

// Another connection holds the write lock: the reason is "database is locked", an IoError, whether the
// file is only read or written.
TEST(Sqlite, ALockedFileSaysItIsLocked) {
  const std::string path = temp_db("locked");
  const auto holder = open_database(path, Access::kReadWrite, "holder");
  holder->exec_script("CREATE TABLE t (x INTEGER)");
  holder->exec_script("BEGIN EXCLUSIVE");
  const auto other = open_database(path, Access::kReadWrite, "other", /*busy_timeout_ms=*/0);
  EXPECT_NE(message_of<IoError>([&] { other->tables(); }).find("other: database is locked"),
            std::string::npos);
  EXPECT_NE(message_of<IoError>([&] { other->transaction([] {}); }).find("other: database is locked"),
            std::string::npos);
  holder->exec_script("COMMIT");
  EXPECT_EQ(other->tables(), std::set<std::string>{"t"});
  fs::remove(path);
}

TEST(Sqlite, ATransactionThatThrowsWritesNothing) {
  const std::string path = temp_db("transaction");
  const auto db = open_database(path, Access::kReadWrite, "test db");
  db->exec_script("CREATE TABLE t (x INTEGER)");
  EXPECT_THROW(db->transaction([&] {
    db->execute("INSERT INTO t VALUES (?)", {int64_t(1)});
    throw ValidationError("no");
  }),
               ValidationError);
  const std::string msg = message_of<IoError>([&] {
    db->transaction([&] {
      db->execute("INSERT INTO t VALUES (2)");
      db->execute("INSERT INTO missing VALUES (3)");
    });
  });
  EXPECT_NE(msg.find("test db: no such table: missing"), std::string::npos) << msg;
  db->transaction([&] { db->execute("INSERT INTO t VALUES (4)"); });
  const Result r = db->query("SELECT group_concat(x) FROM t");
  EXPECT_EQ(checked_text(r.at(0, 0), "t"), "4");
  EXPECT_EQ(db->columns("t"), std::set<std::string>{"x"});
  fs::remove(path);
}

TEST(Sqlite, ParametersBindInOrderAndNullsReadBack) {
  const auto db = open_database(":memory:", Access::kReadWrite, "memory");
  db->exec_script(schema(Engine::kSqlite,
                         "CREATE TABLE t (id INTEGER PRIMARY KEY AUTOINCREMENT, n INTEGER, "
                         "x REAL, s TEXT)"));
  const Result id = db->query("INSERT INTO t (n, x, s) VALUES (?, ?, ?) RETURNING id",
                              {int64_t(-7), 0.1, std::string("it's ?")});
  EXPECT_EQ(checked_int(id.at(0, 0), "t"), 1);
  EXPECT_EQ(db->execute("INSERT INTO t (n, x, s) VALUES (?, ?, ?)", {Value(), Value(), Value()}), 1);
  const Result r = db->query("SELECT n, x, s FROM t ORDER BY id");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(checked_int(r.at(0, 0), "row 1"), -7);
  EXPECT_EQ(checked_real(r.at(0, 1), "row 1"), 0.1);
  EXPECT_EQ(checked_text(r.at(0, 2), "row 1"), "it's ?");
  EXPECT_EQ(checked_optional_int(r.at(1, 0), "row 2"), std::nullopt);
  EXPECT_EQ(checked_optional_text(r.at(1, 2), "row 2"), std::nullopt);
}

TEST(Sqlite, CheckedReadsNameTheRowAndColumn) {
  const auto db = open_database(":memory:", Access::kReadWrite, "memory");
  const Result q = db->query("SELECT 7 AS n, 'yesterday' AS day, NULL AS none, 2.5 AS real");
  EXPECT_EQ(checked_int(q.at(0, 0), "row 1"), 7);
  EXPECT_EQ(checked_text(q.at(0, 1), "row 1"), "yesterday");
  EXPECT_EQ(checked_optional_int(q.at(0, 2), "row 1"), std::nullopt);
  EXPECT_EQ(checked_optional_text(q.at(0, 2), "row 1"), std::nullopt);
  EXPECT_EQ(checked_optional_int(q.at(0, 0), "row 1", 0, 10), 7);
  const auto error = [&](const std::function<void()>& fn) { return message_of<FormatError>(fn); };
  EXPECT_EQ(error([&] { checked_int(q.at(0, 1), "row 1"); }), "row 1: day is 'yesterday', not an integer");
  EXPECT_EQ(error([&] { checked_int(q.at(0, 2), "row 1"); }), "row 1: none is NULL, not an integer");
  EXPECT_EQ(error([&] { checked_int(q.at(0, 0), "row 1", 0, 5); }), "row 1: n is 7, outside [0, 5]");
  EXPECT_EQ(error([&] { checked_text(q.at(0, 3), "row 1"); }), "row 1: real is 2.5, not text");
}

TEST(Database, TheLocationChoosesTheEngineAndPasswordsAreNotShown) {
  EXPECT_TRUE(is_postgres_uri("postgresql://u@host/db"));
  EXPECT_TRUE(is_postgres_uri("postgres://host/db"));
  EXPECT_FALSE(is_postgres_uri("study.sqlite"));
  EXPECT_FALSE(is_postgres_uri("./postgresql://x"));
  EXPECT_EQ(redacted("postgresql://ann:s3cret@db.lab:5432/study"), "postgresql://ann:***@db.lab:5432/study");
  EXPECT_EQ(redacted("postgresql://ann@db.lab/study"), "postgresql://ann@db.lab/study");
  EXPECT_EQ(redacted("postgresql://db.lab/study?user=ann&password=s3cret&sslmode=require"),
            "postgresql://db.lab/study?user=ann&password=***&sslmode=require");
  EXPECT_EQ(redacted("a:b@c.sqlite"), "a:b@c.sqlite");
  // A server that is not there: the server's reason, one IoError naming the store.
  const std::string msg = message_of<IoError>(
      [] { open_database("postgresql://nobody:pw@127.0.0.1:1/none", Access::kReadWrite, "test store"); });
  EXPECT_NE(msg.find("test store: cannot connect to the PostgreSQL server: "), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST(Database, PostgresDdlComesFromTheSqliteDdl) {
  EXPECT_EQ(
      schema(Engine::kPostgres,
             "CREATE TABLE t (id INTEGER PRIMARY KEY AUTOINCREMENT, n INTEGER NOT NULL, x REAL, s TEXT)"),
      "CREATE TABLE t (id BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY, n BIGINT NOT NULL, x "
      "DOUBLE PRECISION, s TEXT)");
  EXPECT_EQ(schema(Engine::kSqlite, "CREATE TABLE t (n INTEGER)"), "CREATE TABLE t (n INTEGER)");
}

}  // namespace
}  // namespace procspace::storage
