// Feature CSV (features/params_csv.hpp): named columns over the defaults, and one-line errors naming the row
// and column.
#include "procspace/features/params_csv.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "procspace/models/error.hpp"

namespace {

using namespace procspace;

TEST(ParamsCsv, NamedColumnsOverrideTheDefaultsInHeaderOrder) {
  const ProceduralModel& m = model("containers");
  const ParamSpec& spec = m.spec();
  const std::vector<Params> rows =
      parse_params_csv(m, "body.radius_bottom , body.height\r\n\n0.1,0.8\r\n 0.2 ,1e-0\n", "p.csv");
  ASSERT_EQ(rows.size(), 2u);
  Params first = spec.defaults(), second = spec.defaults();
  first[spec.index_of("body.radius_bottom")] = 0.1;
  first[spec.index_of("body.height")] = 0.8;
  second[spec.index_of("body.radius_bottom")] = 0.2;
  second[spec.index_of("body.height")] = 1.0;
  EXPECT_EQ(rows[0], first);
  EXPECT_EQ(rows[1], second);
}

TEST(ParamsCsv, ErrorsAreOneLineNamingTheRowAndColumn) {
  const ProceduralModel& m = model("trees");
  const std::string name = m.spec()[0].name;
  auto error_of = [&](const std::string& text) {
    try {
      parse_params_csv(m, text, "p.csv");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"", "'p.csv' is empty"},
      {name + "\n", "'p.csv' has a header but no shapes"},
      {name + ",\n1,1\n", "'p.csv' header, column 2: empty column name"},
      {name + ",body.height\n1,1\n", "'p.csv' header, column 2: unknown trees parameter 'body.height'"},
      {name + "," + name + "\n1,1\n", "'p.csv' header, column 2: parameter '" + name + "' appears twice"},
      {name + "\n\n1,2\n", "'p.csv' row 1 (line 3) has 2 values, the header has 1"},
      {name + "\nnan\n", "'p.csv' row 1 (line 2), column 1: 'nan' is not a finite number for '" + name + "'"},
      {name + "\n1e999\n", "'p.csv' row 1 (line 2), column 1: '1e999' is not a finite number"},
      {name + "\n+1\n", "'p.csv' row 1 (line 2), column 1: '+1' is not a finite number"},
      {name + "\n1e9\n", "'p.csv' row 1 (line 2), column 1: '" + name + "' = 1000000000 is outside ["},
  };
  for (const auto& [text, says] : cases) {
    const std::string what = error_of(text);
    EXPECT_EQ(what.rfind(says, 0), 0u) << text << " -> " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

}  // namespace
