#include "procspace/explorer/session.hpp"

#include <gtest/gtest.h>

#include "common/test_vectors.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"

namespace procspace::explorer {
namespace {

std::string out_dir() {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/explorer_session";
  std::filesystem::create_directories(dir);
  return dir;
}

Session sample_session() {
  Session s;
  s.bundle_path = "/data/bundles/containers";
  s.state.current = vec3(0.125f, -0.3f, 0.7f);
  s.state.step = 0.05;
  s.state.saved = {{"tall vase", vec3(0.1f, 0.2f, 0.3f)}, {"mug", vec3(-0.5f, 0.0f, 0.9f)}};
  s.state.sliders = {0.0, 0.5, 1.0};
  s.state.map = {0.25, 0.75, 1.0 / 3.0};
  return s;
}

TEST(Session, RoundTripIsExact) {
  const Session s = sample_session();
  const std::string path = out_dir() + "/round_trip.json";
  write_session(s, path);
  const Session r = read_session(path);
  EXPECT_EQ(r.bundle_path, s.bundle_path);
  EXPECT_TRUE(r.state == s.state);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(Session, SlidersAreOptional) {
  Session s = sample_session();
  s.state.sliders.clear();
  nlohmann::json j = nlohmann::json::parse(session_to_json(s));
  ASSERT_EQ(j.erase("sliders"), 1u);
  EXPECT_TRUE(parse_session_json(j.dump()).state.sliders.empty());
  // Sessions written before the design map have no "map" selection.
  ASSERT_EQ(j.erase("map"), 1u);
  EXPECT_TRUE(parse_session_json(j.dump()).state.map.empty());
  j["map"] = {0.5, 1.5};
  EXPECT_THROW(parse_session_json(j.dump()), FormatError);
}

void expect_format_error(const std::string& text, const std::string& needle) {
  try {
    parse_session_json(text);
    FAIL() << "accepted: " << text;
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(Session, DamagedFilesAreRejectedWithTheReason) {
  const std::string good = session_to_json(sample_session());
  expect_format_error(good.substr(0, good.size() / 2), "not valid JSON");
  expect_format_error("[]", "not a JSON object");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  };
  expect_format_error(replaced("\"version\": 1", "\"version\": 9"), "version");
  expect_format_error(replaced("procspace-explorer-session", "something-else"), "format");
  expect_format_error(replaced("\"step\": 0.05", "\"step\": 3.0"), "step");
  expect_format_error(replaced("\"name\": \"mug\"", "\"name\": \"\""), "empty name");
  expect_format_error(replaced("\"bundle\"", "\"bundel\""), "missing \"bundle\"");
  expect_format_error(replaced("0.125", "\"x\""), "current");
  // A saved model with a different dimension than the current point.
  Session s = sample_session();
  s.state.saved[1].latent = Eigen::VectorXf::Zero(2);
  expect_format_error(session_to_json(s), "saved model 'mug' has 2 coordinates");
}

TEST(Session, ReadErrorsNameTheFile) {
  EXPECT_THROW(read_session(out_dir() + "/does_not_exist.json"), IoError);
  const std::string path = out_dir() + "/damaged.json";
  write_file_atomically(path, "{\"format\": ");
  try {
    read_session(path);
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace procspace::explorer
