// The throw-away PostgreSQL server of the ctest fixture `postgres` (tests/support/pg_cluster): a fresh
// database per test, and stopping / starting the server for restart tests.
#pragma once
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

#include "procspace/storage/database.hpp"

namespace procspace::testing {

// postgresql://procspace@127.0.0.1:PORT, or nothing when the fixture found no PostgreSQL to start.
inline std::optional<std::string> pg_base_uri() {
  std::ifstream in(std::string(PROCSPACE_PG_STATE) + "/uri");
  std::string uri;
  if (!(in >> uri)) return std::nullopt;
  return uri;
}

// A new, empty database on the test server (named after the test and this process); its URI.
inline std::string fresh_pg_database(const std::string& name) {
  const std::string db = name + "_" + std::to_string(::getpid());
  const auto admin =
      storage::open_database(*pg_base_uri() + "/postgres", storage::Access::kReadWrite, "test server");
  admin->exec_script("DROP DATABASE IF EXISTS " + db + " WITH (FORCE)");
  admin->exec_script("CREATE DATABASE " + db);
  return *pg_base_uri() + "/" + db;
}

// pg_cluster pause / resume: the server stops, then starts again on the same port with the same data.
inline void pg_server(const std::string& action) {
  const std::string command = std::string(PROCSPACE_PG_CLUSTER) + " " + action + " " + PROCSPACE_PG_STATE;
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

}  // namespace procspace::testing

// Skips (with the reason) when the fixture could not start a server: scripts/setup installs postgresql.
#define PROCSPACE_REQUIRE_POSTGRES()                                                             \
  if (!::procspace::testing::pg_base_uri())                                                      \
  GTEST_SKIP() << "no PostgreSQL test server (tests/support/pg_cluster found no PostgreSQL 15; " \
                  "scripts/setup installs it)"
