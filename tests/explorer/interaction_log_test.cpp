#include "procspace/explorer/interaction_log.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

std::string fresh_db(const std::string& name) {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_log";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/" + name;
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

TEST(InteractionLog, RowsAreWrittenAndReadBack) {
  const std::string path = fresh_db("rows.sqlite");
  {
    InteractionLog log(path, "session-a");
    log.record("navigation", "Move +X", {0.1f, 0.2f, 0.3f}, {0.0, 0.25, 1.0});
    log.record("gallery", "Save 'mug'", {0.4f, 0.5f, 0.6f}, {0.5});
  }
  InteractionLog again(path, "session-b");  // reopening keeps the rows
  again.record("sliders", "Edit sliders", {0.0f, 0.0f, 0.0f}, {});
  const auto rows = again.rows();
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].session_id, "session-a");
  EXPECT_EQ(rows[0].pane, "navigation");
  EXPECT_EQ(rows[0].action, "Move +X");
  ASSERT_EQ(rows[0].latent.size(), 3u);
  EXPECT_NEAR(rows[0].latent[2], 0.3f, 1e-6f);
  ASSERT_EQ(rows[0].params.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0].params[1], 0.25);
  EXPECT_EQ(rows[2].session_id, "session-b");
  EXPECT_TRUE(rows[2].params.empty());
  EXPECT_GT(rows[0].timestamp_ms, 1600000000000);  // after 2020, in milliseconds
  EXPECT_LE(rows[0].timestamp_ms, rows[1].timestamp_ms);
}

TEST(InteractionLog, UnopenableFileThrowsIoError) {
  EXPECT_THROW(InteractionLog("/nonexistent-dir/for/sure/log.sqlite", "x"), IoError);
}

TEST(InteractionLog, SessionIdsAreSixteenHexDigitsAndDiffer) {
  const std::string a = InteractionLog::new_session_id();
  const std::string b = InteractionLog::new_session_id();
  EXPECT_EQ(a.size(), 16u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

}  // namespace
}  // namespace procspace::explorer
