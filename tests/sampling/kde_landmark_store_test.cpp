// The SQLite landmark store: round trip, transactions, crash safety, damaged rows.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"

namespace procspace::kde {
namespace {

class ThreeParams : public ProceduralModel {
 public:
  std::string name() const override { return "three"; }
  std::string description() const override { return "test model"; }
  const ParamSpec& spec() const override { return spec_; }
  const std::vector<Preset>& presets() const override { return presets_; }
  Mesh generate(const Params&) const override { return {}; }

 private:
  ParamSpec spec_{{{"a", 0.0, 2.0, 1.0, ""}, {"b", -1.0, 1.0, 0.0, ""}, {"c", 0.0, 10.0, 5.0, ""}}};
  std::vector<Preset> presets_{{"low", "", {{"a", 0.5}}}, {"high", "", {{"a", 1.5}, {"c", 9.0}}}};
};

std::string temp_db(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() /
                 ("procspace_kde_" + name + "_" + std::to_string(::getpid()) + ".sqlite");
  std::filesystem::remove(p);
  return p.string();
}

void raw_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
}

TEST(KdeLandmarkStore, RoundTripSeedAddListRemove) {
  const ThreeParams m;
  const std::string path = temp_db("roundtrip");
  int64_t user_id = 0;
  {
    LandmarkStore store(path);
    EXPECT_EQ(store.seed_presets(m), 2u);
    EXPECT_EQ(store.seed_presets(m), 0u);  // idempotent
    user_id = store.add(m, {0.25, -0.5, 3.0}, LandmarkSource::kUser);
  }
  LandmarkStore store(path);  // reopened: everything committed is there
  const std::vector<StoredLandmark> rows = store.list(m);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].source, LandmarkSource::kPreset);
  EXPECT_EQ(rows[0].name, "low");
  EXPECT_EQ(rows[1].raw, (Params{1.5, 0.0, 9.0}));
  EXPECT_EQ(rows[2].raw, (Params{0.25, -0.5, 3.0}));
  EXPECT_EQ(rows[2].spec_hash, m.spec().hash());
  EXPECT_GT(rows[2].created_unix, 0);
  const Eigen::MatrixXd x = store.normalized(m);
  EXPECT_NEAR(x(2, 0), 0.125, 1e-12);
  EXPECT_NEAR(x(2, 1), 0.25, 1e-12);
  store.remove(user_id);
  EXPECT_EQ(store.count("three"), 2u);
  EXPECT_THROW(store.remove(user_id), ParamError);
  EXPECT_THROW(store.add(m, {5.0, 0.0, 0.0}, LandmarkSource::kUser), ParamError);
  std::filesystem::remove(path);
}

TEST(KdeLandmarkStore, AddAllIsAllOrNothing) {
  const ThreeParams m;
  const std::string path = temp_db("txn");
  LandmarkStore store(path);
  store.add(m, {1.0, 0.0, 1.0}, LandmarkSource::kUser);
  EXPECT_THROW(store.add_all(m, {{1.0, 0.0, 1.0}, {1.0, 7.0, 1.0}, {1.0, 0.0, 2.0}}, LandmarkSource::kUser),
               ParamError);
  EXPECT_EQ(store.count("three"), 1u);
  EXPECT_EQ(store.add_all(m, {{1.0, 0.0, 1.0}, {1.0, 0.5, 1.0}}, LandmarkSource::kUser).size(), 2u);
  EXPECT_EQ(store.count("three"), 3u);
  std::filesystem::remove(path);
}

TEST(KdeLandmarkStore, CrashLosesNothingCommitted) {
  const ThreeParams m;
  const std::string path = temp_db("crash");
  { LandmarkStore(path).add(m, {1.0, 0.0, 1.0}, LandmarkSource::kUser); }
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // Commit one row, then die in the middle of another transaction.
    LandmarkStore store(path);
    store.add(m, {2.0, 0.0, 1.0}, LandmarkSource::kUser);
    sqlite3* db = nullptr;
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(
        db,
        "BEGIN IMMEDIATE; INSERT INTO landmarks (model, spec_hash, params, source, name, created_unix) "
        "SELECT model, spec_hash, params, source, name, created_unix FROM landmarks;",
        nullptr, nullptr, nullptr);
    ::_exit(0);  // no COMMIT, no close
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  LandmarkStore store(path);
  const std::vector<StoredLandmark> rows = store.list(m);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1].raw[0], 2.0);
  std::filesystem::remove(path);
}

TEST(KdeLandmarkStore, DamagedRowsGiveErrorsNamingTheRow) {
  const ThreeParams m;
  const std::string path = temp_db("damaged");
  int64_t id = 0;
  { id = LandmarkStore(path).add(m, {1.0, 0.0, 1.0}, LandmarkSource::kUser); }
  const std::string row = "row " + std::to_string(id);
  auto expect_error = [&](const std::string& update, const std::string& what) {
    raw_sql(path, "UPDATE landmarks SET " + update + " WHERE id = " + std::to_string(id));
    LandmarkStore store(path);
    try {
      store.list(m);
      ADD_FAILURE() << "no error for " << update;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(row), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  };
  expect_error("spec_hash = 'deadbeefdeadbeef'", "spec hash");
  raw_sql(path, "UPDATE landmarks SET spec_hash = '" + m.spec().hash() + "'");
  expect_error("params = '[1.0, 0.0]'", "2 parameters");
  expect_error("params = '[1.0, null, 1.0]'", "'b'");
  expect_error("params = '[1.0, 0.0, NaN]'", "JSON");
  expect_error("params = '[1.0, 0.0, 11.0]'", "c");
  expect_error("params = '[1.0, 0.0, 1.0]', source = 'alien'", "source");
  std::filesystem::remove(path);
}

TEST(KdeLandmarkStore, RejectsForeignDatabases) {
  const std::string path = temp_db("foreign");
  raw_sql(path,
          "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);"
          "INSERT INTO meta VALUES ('format', 'something-else'), ('version', '1');");
  EXPECT_THROW(LandmarkStore store(path), FormatError);
  std::filesystem::remove(path);
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Another application's database, garbage, or (read-only) an empty file: refused, and the file is
// byte-identical afterwards: no meta or landmarks table is created in it (issue 16).
TEST(KdeLandmarkStore, ForeignFilesAreRefusedUntouched) {
  const std::string path = temp_db("unrelated");
  raw_sql(path,
          "CREATE TABLE photos (id INTEGER PRIMARY KEY, title TEXT); INSERT INTO photos VALUES (1, 'x');");
  for (const StoreAccess access : {StoreAccess::kReadWrite, StoreAccess::kReadOnly}) {
    const std::string before = file_bytes(path);
    try {
      LandmarkStore store(path, access);
      ADD_FAILURE() << "an unrelated database opened as a landmark store";
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find("not a landmark database"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("photos"), std::string::npos) << e.what();
    }
    EXPECT_EQ(file_bytes(path), before);
  }
  std::ofstream(path, std::ios::binary | std::ios::trunc) << std::string(4096, 'x');
  const std::string garbage = file_bytes(path);
  EXPECT_THROW(LandmarkStore store(path), FormatError);
  EXPECT_EQ(file_bytes(path), garbage);
  std::ofstream(path, std::ios::binary | std::ios::trunc);
  EXPECT_THROW(LandmarkStore store(path, StoreAccess::kReadOnly), FormatError);
  EXPECT_EQ(std::filesystem::file_size(path), 0u);
  std::filesystem::remove(path);
  EXPECT_THROW(LandmarkStore store(path, StoreAccess::kReadOnly), IoError);  // missing: not created
  EXPECT_FALSE(std::filesystem::exists(path));
}

// Another writer holds the lock past the busy timeout: the error says so, it does not call the file foreign.
TEST(KdeLandmarkStore, ALockedStoreSaysItIsLocked) {
  const std::string path = temp_db("locked");
  { LandmarkStore store(path); }
  sqlite3* holder = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &holder), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(holder, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  try {
    LandmarkStore store(path, StoreAccess::kReadOnly);
    ADD_FAILURE() << "a locked store opened";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("database is locked"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("not a landmark database"), std::string::npos) << e.what();
  }
  sqlite3_exec(holder, "COMMIT", nullptr, nullptr, nullptr);
  sqlite3_close(holder);
  std::filesystem::remove(path);
}

TEST(KdeLandmarkStore, ReadOnlyListsAndNeverWrites) {
  const ThreeParams m;
  const std::string path = temp_db("read_only");
  { LandmarkStore(path).add(m, {1.0, 0.0, 1.0}, LandmarkSource::kUser); }
  const std::string before = file_bytes(path);
  LandmarkStore store(path, StoreAccess::kReadOnly);
  EXPECT_EQ(store.list(m).size(), 1u);
  EXPECT_THROW(store.add(m, {1.0, 0.0, 1.0}, LandmarkSource::kUser), Error);
  EXPECT_EQ(file_bytes(path), before);
  std::filesystem::remove(path);
}

// The semantic layout (2009 §4.1): a writer adds the `layout` table to an older store, a reader never does;
// positions are kept across sessions, validated on read and removed with their landmark.
TEST(KdeLandmarkStore, LayoutIsKeptMigratedByWritersOnlyAndValidated) {
  const ThreeParams m;
  const std::string path = temp_db("layout");
  int64_t low = 0, high = 0;
  {
    LandmarkStore store(path);
    store.seed_presets(m);
    low = store.list(m)[0].id;
    high = store.list(m)[1].id;
  }
  raw_sql(path, "DROP TABLE layout");  // a store written before the layout
  const std::string before = file_bytes(path);
  {
    const LandmarkStore reader(path, StoreAccess::kReadOnly);
    EXPECT_TRUE(reader.layout(m).empty());
  }
  EXPECT_EQ(file_bytes(path), before);
  {
    LandmarkStore store(path);  // migrates
    EXPECT_TRUE(store.layout(m).empty());
    store.set_layout(low, {0.5, -0.25});
    store.set_layout(high, {1.0, 2.0});
    store.set_layout(high, {-1.0, 3.0});  // a second move replaces the first
    EXPECT_THROW(store.set_layout(high + 100, {0.0, 0.0}), ParamError);
    EXPECT_THROW(store.set_layout(low, {std::nan(""), 0.0}), ParamError);
  }
  {
    LandmarkStore store(path);  // the next session sees the layout
    const std::map<int64_t, Eigen::Vector2d> layout = store.layout(m);
    ASSERT_EQ(layout.size(), 2u);
    EXPECT_EQ(layout.at(low), Eigen::Vector2d(0.5, -0.25));
    EXPECT_EQ(layout.at(high), Eigen::Vector2d(-1.0, 3.0));
    store.clear_layout(low);
    store.remove(high);
    EXPECT_TRUE(store.layout(m).empty());
    store.set_layout(low, {0.0, 0.0});
  }
  raw_sql(path, "UPDATE layout SET x = 'left'");
  EXPECT_THROW(LandmarkStore(path).layout(m), FormatError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace procspace::kde
