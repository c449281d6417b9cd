#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "procspace/models/error.hpp"
#include "procspace/study/study.hpp"

namespace procspace::study {
namespace {

nlohmann::json valid_json() {
  return nlohmann::json::parse(to_json(default_study("containers")));
}

// The message of the Error that parse_study throws for `j`, or "" when it parses.
std::string error_of(const nlohmann::json& j) {
  try {
    parse_study(j.dump(), "s.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(StudyFile, DefaultStudyRoundTrips) {
  const Study s = default_study("containers");
  const Study back = parse_study(to_json(s));
  EXPECT_EQ(to_json(back), to_json(s));
  ASSERT_EQ(back.tasks.size(), 2u);
  EXPECT_EQ(back.tasks[1].kind, TaskKind::kReplicate);
  EXPECT_EQ(back.tasks[1].target, 0);
  EXPECT_EQ(back.catalog_count, 1000);
  EXPECT_EQ(back.questionnaire.scale, 5);
  EXPECT_FALSE(back.questionnaire.items.empty());
}

TEST(StudyFile, UnknownTaskInterfaceNamesTheField) {
  nlohmann::json j = valid_json();
  j["tasks"].push_back(j["tasks"][0]);
  j["tasks"][2]["interface"] = "foo";
  EXPECT_NE(error_of(j).find("tasks[2].interface: unknown interface \"foo\""), std::string::npos)
      << error_of(j);
}

TEST(StudyFile, InterfaceNotInTheStudyNamesTheField) {
  nlohmann::json j = valid_json();
  j["tasks"][1]["interface"] = "map";
  EXPECT_NE(error_of(j).find("tasks[1].interface: \"map\" is not one of the study's interfaces"),
            std::string::npos)
      << error_of(j);
}

TEST(StudyFile, EachBadFieldIsNamed) {
  struct Case {
    std::function<void(nlohmann::json&)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](auto& j) { j["version"] = 9; }, "version: 9 is not supported"},
      {[](auto& j) { j["format"] = "x"; }, "format: must be \"procspace-study\""},
      {[](auto& j) { j.erase("model"); }, "model: is missing"},
      {[](auto& j) { j["model"] = "boats"; }, "model: unknown model \"boats\""},
      {[](auto& j) { j["interfaces"][1] = "sliders"; }, "interfaces[1]: \"sliders\" is listed twice"},
      {[](auto& j) { j["interfaces"][0] = 3; }, "interfaces[0]: must be a string"},
      {[](auto& j) { j["counterbalancing"] = "zigzag"; }, "counterbalancing: unknown scheme \"zigzag\""},
      {[](auto& j) { j["catalog"]["count"] = -1; }, "catalog.count: -1 is outside [0, 10000]"},
      {[](auto& j) { j["catalog"]["colour"] = 1; }, "catalog.colour: unknown key"},
      {[](auto& j) { j["tasks"][1]["target"] = 1; }, "tasks[1].target: 1 is not an earlier task"},
      {[](auto& j) { j["tasks"][0]["kind"] = "paint"; }, "tasks[0].kind: unknown kind \"paint\""},
      {[](auto& j) { j["tasks"][0]["time_limit_s"] = "soon"; }, "tasks[0].time_limit_s: must be a number"},
      {[](auto& j) { j["tasks"][0]["time_limit_s"] = -5; }, "tasks[0].time_limit_s: -5 is outside"},
      {[](auto& j) { j["tasks"] = nlohmann::json::array(); }, "tasks: must hold at least one task"},
      {[](auto& j) { j["questionnaire"]["scale"] = 6; }, "questionnaire.scale: 6 is not 5 or 7"},
      {[](auto& j) { j["questionnaire"]["items"][1]["id"] = j["questionnaire"]["items"][0]["id"]; },
       "questionnaire.items[1].id: \"easy_to_learn\" is used twice"},
      {[](auto& j) { j["questionnaire"]["items"][0]["text"] = ""; },
       "questionnaire.items[0].text: must not be empty"},
      {[](auto& j) { j["interfaces"].push_back("map"); },
       "counterbalancing: \"reverse\" (groups A/B) needs exactly two"},
      {[](auto& j) { j["extra"] = true; }, "extra: unknown key"},
  };
  for (const Case& c : cases) {
    nlohmann::json j = valid_json();
    c.edit(j);
    const std::string message = error_of(j);
    EXPECT_NE(message.find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in '" << message << "'";
    EXPECT_EQ(message.rfind("s.json: ", 0), 0u) << message;  // the file is named first
  }
}

// Integers that do not fit (2^40 read as 0 by an int cast), numbers beyond a double, keys given twice.
TEST(StudyFile, IntegersAreRangeCheckedAndJsonIsStrict) {
  nlohmann::json j = valid_json();
  j["tasks"][1]["target"] = 1099511627776ull;  // 2^40
  EXPECT_NE(error_of(j).find("s.json: field 'tasks[1].target' = 1099511627776 is outside"), std::string::npos)
      << error_of(j);
  j = valid_json();
  j["version"] = 4294967297ull;  // 2^32 + 1
  EXPECT_NE(error_of(j).find("'version'"), std::string::npos) << error_of(j);
  const std::string text = to_json(default_study("containers"));
  const auto parse_error = [](const std::string& t) {
    try {
      parse_study(t, "s.json");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no FormatError");
  };
  std::string huge = text;
  const size_t value = huge.find("\"time_limit_s\": ") + 16;
  huge.replace(value, huge.find_first_of(",\n}", value) - value, "1e400");
  EXPECT_NE(parse_error(huge).find("s.json: field 'time_limit_s' holds a number too large"),
            std::string::npos)
      << parse_error(huge);
  std::string twice = text;
  twice.insert(twice.find('{') + 1, "\"name\": \"other\",");
  EXPECT_NE(parse_error(twice).find("s.json: field 'name' is given twice"), std::string::npos)
      << parse_error(twice);
}

TEST(StudyFile, NotJsonIsAFormatError) {
  EXPECT_THROW(parse_study("{\"format\": ", "broken.json"), FormatError);
}

TEST(StudyFile, ResolveBundleFindsTheShippedBundleByName) {
  const std::string dir = resolve_bundle("containers");
  EXPECT_EQ(bundle_model(dir), "containers");
  EXPECT_THROW(resolve_bundle("no-such-model"), IoError);
}

}  // namespace
}  // namespace procspace::study
