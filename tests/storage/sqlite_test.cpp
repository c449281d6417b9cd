// The SQLite layer: SQLite's reason on failure as the right procspace error, all-or-nothing transactions,
// typed column reads that name the row and column.
#include "procspace/storage/sqlite.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "procspace/models/error.hpp"

namespace procspace::storage {
namespace {

namespace fs = std::filesystem;

std::string temp_db(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("procspace_storage_" + name + "_" + std::to_string(::getpid()) + ".sqlite");
  fs::remove(p);
  return p.string();
}

template <class E>
std::string message_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error of the expected type";
  return "";
}

TEST(Sqlite, AMissingFileOpenedReadOnlyIsAnIoErrorAndIsNotCreated) {
  const std::string path = temp_db("missing");
  const std::string msg =
      message_of<IoError>([&] { SqliteFile file(path, Access::kReadOnly, "test db " + path); });
  EXPECT_NE(msg.find("test db " + path + ": cannot open: unable to open database file"), std::string::npos)
      << msg;
  EXPECT_FALSE(fs::exists(path));
}

TEST(Sqlite, GarbageIsAFormatErrorAndIsLeftUntouched) {
  const std::string path = temp_db("garbage");
  std::ofstream(path, std::ios::binary) << std::string(4096, 'x');
  for (const Access access : {Access::kReadOnly, Access::kReadWrite}) {
    SqliteFile file(path, access, "test db");
    const std::string msg = message_of<FormatError>([&] { file.tables(); });
    EXPECT_NE(msg.find("test db: file is not a database"), std::string::npos) << msg;
  }
  EXPECT_EQ(fs::file_size(path), 4096u);
  fs::remove(path);
}

// Another connection holds the write lock: the reason is "database is locked", an IoError, whether the
// file is only read or written.
TEST(Sqlite, ALockedFileSaysItIsLocked) {
  const std::string path = temp_db("locked");
  SqliteFile holder(path, Access::kReadWrite, "holder");
  holder.exec("CREATE TABLE t (x INTEGER)");
  holder.exec("BEGIN EXCLUSIVE");
  SqliteFile other(path, Access::kReadWrite, "other", /*busy_timeout_ms=*/0);
  EXPECT_NE(message_of<IoError>([&] { other.tables(); }).find("other: database is locked"),
            std::string::npos);
  EXPECT_NE(message_of<IoError>([&] { other.transaction([] {}); }).find("other: database is locked"),
            std::string::npos);
  holder.exec("COMMIT");
  EXPECT_EQ(other.tables(), std::set<std::string>{"t"});
  fs::remove(path);
}

TEST(Sqlite, ATransactionThatThrowsWritesNothing) {
  const std::string path = temp_db("transaction");
  SqliteFile file(path, Access::kReadWrite, "test db");
  file.exec("CREATE TABLE t (x INTEGER)");
  EXPECT_THROW(file.transaction([&] {
    file.db().exec("INSERT INTO t VALUES (1)");
    throw ValidationError("no");
  }),
               ValidationError);
  const std::string msg = message_of<IoError>([&] {
    file.transaction([&] {
      file.db().exec("INSERT INTO t VALUES (2)");
      file.db().exec("INSERT INTO missing VALUES (3)");
    });
  });
  EXPECT_NE(msg.find("test db: no such table: missing"), std::string::npos) << msg;
  file.transaction([&] { file.db().exec("INSERT INTO t VALUES (4)"); });
  SQLite::Statement q(file.db(), "SELECT group_concat(x) FROM t");
  ASSERT_TRUE(q.executeStep());
  EXPECT_EQ(q.getColumn(0).getString(), "4");
  EXPECT_EQ(file.columns("t"), std::set<std::string>{"x"});
  fs::remove(path);
}

TEST(Sqlite, CheckedReadsNameTheRowAndColumn) {
  SqliteFile file(":memory:", Access::kReadWrite, "memory");
  SQLite::Statement q(file.db(), "SELECT 7 AS n, 'yesterday' AS day, NULL AS none, 2.5 AS real");
  ASSERT_TRUE(q.executeStep());
  EXPECT_EQ(checked_int(q.getColumn(0), "row 1"), 7);
  EXPECT_EQ(checked_text(q.getColumn(1), "row 1"), "yesterday");
  EXPECT_EQ(checked_optional_int(q.getColumn(2), "row 1"), std::nullopt);
  EXPECT_EQ(checked_optional_text(q.getColumn(2), "row 1"), std::nullopt);
  EXPECT_EQ(checked_optional_int(q.getColumn(0), "row 1", 0, 10), 7);
  const auto error = [&](const std::function<void()>& fn) { return message_of<FormatError>(fn); };
  EXPECT_EQ(error([&] { checked_int(q.getColumn(1), "row 1"); }),
            "row 1: day is 'yesterday', not an integer");
  EXPECT_EQ(error([&] { checked_int(q.getColumn(2), "row 1"); }), "row 1: none is NULL, not an integer");
  EXPECT_EQ(error([&] { checked_int(q.getColumn(0), "row 1", 0, 5); }), "row 1: n is 7, outside [0, 5]");
  EXPECT_EQ(error([&] { checked_text(q.getColumn(3), "row 1"); }), "row 1: real is 2.5, not text");
}

}  // namespace
}  // namespace procspace::storage
