// `procspace params --json` (the spec and its design prior) and `sheet --prior`, run as the built binary.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;

class ModelCli : public CliTest {};

// Issue 12: every parameter carries its prior, and the model its mixture.
TEST_F(ModelCli, ParamsJsonShowsTheDesignPrior) {
  const RunResult r = run_procspace("params containers --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output.substr(r.output.find('{')));
  ASSERT_EQ(j.at("params").size(), 72u);
  for (const nlohmann::json& p : j.at("params")) {
    const nlohmann::json& prior = p.at("prior");
    EXPECT_GE(prior.at("lo").get<double>(), p.at("min").get<double>()) << p.at("name");
    EXPECT_LE(prior.at("hi").get<double>(), p.at("max").get<double>()) << p.at("name");
  }
  const auto find = [&](const std::string& name) {
    for (const nlohmann::json& p : j.at("params"))
      if (p.at("name") == name) return p.at("prior");
    return nlohmann::json();
  };
  EXPECT_EQ(find("panels.count").at("kind"), "count");
  EXPECT_GT(find("panels.count").at("absent").at("probability").get<double>(), 0.0);
  EXPECT_EQ(find("panels.width").at("needs"), "panels.count");
  EXPECT_EQ(find("body.wall_thickness").at("kind"), "log-uniform");
  EXPECT_EQ(j.at("design_prior").at("presets"), 14);
}

TEST_F(ModelCli, SheetDrawsFromTheChosenPrior) {
  ASSERT_EQ(run_procspace("sheet trees --random 2 --size 64 --out " + path("d.png")).code, 0);
  ASSERT_EQ(run_procspace("sheet trees --random 2 --size 64 --prior uniform --out " + path("u.png")).code, 0);
  EXPECT_NE(slurp(path("d.png")), slurp(path("u.png")));
  const RunResult bad = run_procspace("sheet trees --prior flat --out " + path("b.png"));
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--prior"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(path("b.png")));
}

}  // namespace
