#include "procspace/models/params_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "procspace/models/error.hpp"

namespace fs = std::filesystem;

namespace procspace {
namespace {

// The first registered model and one of its parameters (the test must not depend on a rule set's names).
const ProceduralModel& first_model() {
  return model(model_names().front());
}

std::string json_with(const std::string& params, const std::string& model_name = "",
                      const std::string& extra = "") {
  const std::string name = model_name.empty() ? first_model().name() : model_name;
  return "{\"model\": \"" + name + "\", \"version\": 1" + extra + ", \"params\": {" + params + "}}";
}

template <typename E>
void expect_error_naming(const std::string& text, const std::string& needle) {
  try {
    parse_params_json(text);
    ADD_FAILURE() << "parsed: " << text;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(ParamsJson, ParsesAndFillsDefaults) {
  const ProceduralModel& m = first_model();
  const Param& p = m.spec()[0];
  const double value = p.min + 0.25 * (p.max - p.min);
  const NamedParams parsed =
      parse_params_json(json_with("\"" + p.name + "\": " + nlohmann::json(value).dump()));
  EXPECT_EQ(parsed.model, m.name());
  ASSERT_EQ(parsed.values.size(), m.spec().size());
  EXPECT_DOUBLE_EQ(parsed.values[0], value);
  for (size_t i = 1; i < m.spec().size(); ++i) EXPECT_EQ(parsed.values[i], m.spec()[i].default_value);
}

TEST(ParamsJson, RoundTripsEveryModelThroughAFile) {
  const std::string path =
      (fs::temp_directory_path() / ("procspace-params-" + std::to_string(getpid()) + ".json")).string();
  for (const std::string& name : model_names()) {
    const ProceduralModel& m = model(name);
    const Params raw = m.random(5);
    write_params_json(m, raw, path);
    const NamedParams back = read_params_json(path);
    EXPECT_EQ(back.model, name);
    ASSERT_EQ(back.values.size(), raw.size());
    for (size_t i = 0; i < raw.size(); ++i)
      EXPECT_EQ(back.values[i], raw[i]) << m.spec()[i].name;  // JSON doubles round-trip
    const auto j = nlohmann::json::parse(params_to_json(m, raw));
    EXPECT_EQ(j["spec_hash"], m.spec().hash());
    EXPECT_EQ(j["version"], kParamsJsonVersion);
  }
  fs::remove(path);
}

TEST(ParamsJson, VersionIsOptionalButChecked) {
  EXPECT_NO_THROW(parse_params_json("{\"model\": \"" + first_model().name() + "\", \"params\": {}}"));
  expect_error_naming<FormatError>(
      "{\"model\": \"" + first_model().name() + "\", \"version\": 2, \"params\": {}}", "'version' must be 1");
  expect_error_naming<FormatError>(
      "{\"model\": \"" + first_model().name() + "\", \"version\": \"1\", \"params\": {}}", "'version'");
}

TEST(ParamsJson, UnknownNamesAreErrorsNamingThem) {
  expect_error_naming<ParamError>(json_with("\"no.such.slider\": 0.5"), "'no.such.slider'");
}

TEST(ParamsJson, UnknownModelIsAnErrorListingTheKnownOnes) {
  expect_error_naming<ParamError>(json_with("", "teapots"), "unknown model 'teapots'");
  expect_error_naming<ParamError>(json_with("", "teapots"), first_model().name());
}

TEST(ParamsJson, NullStandsForNaNAndIsRejected) {
  const std::string name = first_model().spec()[0].name;
  expect_error_naming<ParamError>(json_with("\"" + name + "\": null"), "'" + name + "'");
  expect_error_naming<ParamError>(json_with("\"" + name + "\": \"0.5\""), "'" + name + "'");
  expect_error_naming<FormatError>(json_with("\"" + name + "\": NaN"), "not valid JSON");
}

TEST(ParamsJson, OutOfRangeNamesTheParameter) {
  const Param& p = first_model().spec()[0];
  expect_error_naming<ParamError>(json_with("\"" + p.name + "\": " + nlohmann::json(p.max + 1.0).dump()),
                                  "'" + p.name + "'");
  expect_error_naming<ParamError>(json_with("\"" + p.name + "\": " + nlohmann::json(p.min - 1.0).dump()),
                                  "'" + p.name + "'");
}

TEST(ParamsJson, StructureErrors) {
  expect_error_naming<FormatError>("{\"model\": ", "not valid JSON");
  expect_error_naming<FormatError>("[1, 2]", "top level");
  expect_error_naming<FormatError>("{\"params\": {}}", "'model'");
  expect_error_naming<FormatError>("{\"model\": \"" + first_model().name() + "\", \"params\": [1]}",
                                   "'params'");
  EXPECT_THROW(read_params_json("/nonexistent/procspace.json"), IoError);
}

// Issue 16: 1e400 ended as "internal error", a repeated key silently took the last value, and a version
// of 2^32 + 1 read as 1.
TEST(ParamsJson, StrictJsonNamesTheField) {
  const std::string name = first_model().spec()[0].name;
  expect_error_naming<FormatError>(json_with("\"" + name + "\": 1e400"), "'" + name + "'");
  expect_error_naming<FormatError>(json_with("\"" + name + "\": 1e400"), "too large");
  expect_error_naming<FormatError>(json_with("\"" + name + "\": 0.5, \"" + name + "\": 0.6"),
                                   "'" + name + "' is given twice");
  expect_error_naming<FormatError>(
      "{\"model\": \"" + first_model().name() + "\", \"version\": 4294967297, \"params\": {}}", "'version'");
}

TEST(ParamsJson, WriterRejectsInvalidParams) {
  const ProceduralModel& m = first_model();
  Params raw = m.spec().defaults();
  raw[0] = m.spec()[0].max + 1.0;
  EXPECT_THROW(params_to_json(m, raw), ParamError);
  EXPECT_THROW(params_to_json(m, Params{}), ParamError);
}

}  // namespace
}  // namespace procspace
