// Files that lie are refused by every command that reads them: exit code 2, one line on stderr naming the
// file and what is wrong, and the scratch folder (inputs included) byte-identical afterwards; a loader
// creates nothing (docs/RELIABILITY.md, "Loaders and files"; issue 16).
#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace procspace::test;
using nlohmann::json;

class LoadersCli : public CliTest {
 protected:
  // A copy of a shipped bundle as DIR/name, its manifest edited by `edit`.
  void bundle(const std::string& name, const std::string& model, const std::function<void(json&)>& edit) {
    fs::copy(fs::path(PROCSPACE_SOURCE_DIR) / "data/bundles" / model, dir_ / name,
             fs::copy_options::recursive);
    const fs::path manifest = dir_ / name / "manifest.json";
    json m = json::parse(slurp(manifest));
    edit(m);
    std::ofstream(manifest, std::ios::trunc) << m.dump(1);
  }
};

TEST_F(LoadersCli, BundlesWhoseTensorsLieAreRefusedByEveryConsumer) {
  bundle("wraps", "containers", [](json& m) { m["weights"]["tensors"][1]["offset"] = UINT64_MAX - 3; });
  bundle("past_end", "containers",
         [](json& m) { m["weights"]["tensors"][1]["offset"] = m["weights"]["bytes"].get<uint64_t>() - 4; });
  bundle("overlaps", "containers",
         [](json& m) { m["weights"]["tensors"][1]["offset"] = m["weights"]["tensors"][0]["offset"]; });
  bundle("outside", "containers", [](json& m) { m["weights"]["file"] = "../outside.bin"; });
  fs::copy_file(dir_ / "outside/weights.bin", dir_ / "outside.bin");
  write("params.json",
        slurp(fs::path(PROCSPACE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_params_json/containers.json"));
  const std::vector<std::pair<std::string, std::string>> damages = {{"wraps", "runs past the end"},
                                                                    {"past_end", "runs past the end"},
                                                                    {"overlaps", "overlaps"},
                                                                    {"outside", "inside the bundle folder"}};
  for (const auto& [name, says] : damages) {
    const std::string b = "DIR/" + name;
    expect_refused("decode " + b + " --latent 0,0,0 --out DIR/p.json", {name, says});
    expect_refused("encode " + b + " --params DIR/params.json", {name, says});
    expect_refused("grid " + b + " --out DIR/g.png", {name, says});
    expect_refused("eval " + b + " --densities 2 --json DIR/e.json", {name, says});
    expect_refused("study simulate --model " + b + " --participants 1 --out DIR/s.sqlite", {name, says});
  }
}

TEST_F(LoadersCli, AFileThatIsNoStudyDatabaseIsRefusedAndNeverMigrated) {
  write("empty.sqlite", "");  // SQLite opens an empty file as an empty database: tables would appear in it
  write("garbage.sqlite", std::string(4096, 'x'));
  write("study.json", "{\"format\": \"procspace-study\", \"version\": 1e400}");
  for (const std::string db : {"DIR/empty.sqlite", "DIR/garbage.sqlite"}) {
    expect_refused("study report " + db + " --out DIR/report --no-features", {db.substr(4)});
    expect_refused("study export " + db + " --out DIR/events.csv", {db.substr(4)});
    expect_refused("study simulate --model containers --participants 1 --study DIR/study.json --out " + db,
                   {"study.json", "1e400"});
  }
  expect_refused("study simulate --model containers --participants 1 --out DIR/garbage.sqlite",
                 {"garbage.sqlite"});
}

TEST_F(LoadersCli, DatasetManifestsThatLieAreRefusedBeforeTraining) {
  const SplitResult made =
      run_procspace_split("sample containers --target 4 --max-iter 2 --threads 1 --out " + path("ds"));
  ASSERT_EQ(made.code, 0) << made.err;
  const json manifest = json::parse(slurp(dir_ / "ds/manifest.json"));
  const std::vector<std::pair<std::string, std::function<void(json&)>>> lies = {
      {"model", [](json& m) { m["model"] = "teapots"; }},
      {"spec", [](json& m) { m["model"] = "trees"; }},
      {"spec_hash", [](json& m) { m["spec_hash"] = "0123456789abcdef"; }},
      {"format", [](json& m) { m["format"] = "procspace-bundle"; }},
      {"feature_layout", [](json& m) { m["feature_layout"] = json::array(); }},
      {"version", [](json& m) { m["version"] = 4294967297ull; }},
      {"rows", [](json& m) { m["rows"] = 12.5; }},
  };
  for (const auto& [says, lie] : lies) {
    json m = manifest;
    lie(m);
    fs::copy(dir_ / "ds", dir_ / ("ds_" + says), fs::copy_options::recursive);
    std::ofstream(dir_ / ("ds_" + says) / "manifest.json", std::ios::trunc) << m.dump(1);
  }
  // A key given twice: the last value would win silently.
  fs::copy(dir_ / "ds", dir_ / "ds_twice", fs::copy_options::recursive);
  std::ofstream(dir_ / "ds_twice/manifest.json", std::ios::trunc)
      << "{\"model\": \"trees\"," << manifest.dump().substr(1);
  for (const std::string name :
       {"model", "spec", "spec_hash", "format", "feature_layout", "version", "rows", "twice"}) {
    const std::string ds = "DIR/ds_" + name;
    const std::string says = name == "twice"  ? "'model' is given twice"
                             : name == "spec" ? "another model"
                                              : name;
    expect_refused("train " + ds + " --out DIR/bundle --epochs 1 --threads 1", {"ds_" + name, says});
    expect_refused("cv " + ds + " --json DIR/cv.json --folds 2 --epochs 1 --threads 1", {"ds_" + name, says});
  }
}

TEST_F(LoadersCli, NumbersBeyondADoubleAreFormatErrorsNotInternalErrors) {
  write("params.json", "{\"model\": \"containers\", \"version\": 1, \"params\": {\"body.height\": 1e400}}");
  write("study.json", "{\"format\": \"procspace-study\", \"version\": 1, \"target\": 1e400}");
  write("quartets.txt", "a b c d 1e308\n");
  expect_refused("generate containers --params DIR/params.json --out DIR/out.json", {"params.json", "1e400"});
  expect_refused(
      "encode " + std::string(PROCSPACE_SOURCE_DIR) + "/data/bundles/containers --params DIR/params.json",
      {"params.json", "1e400"});
  expect_refused("study validate DIR/study.json", {"study.json"});
  expect_refused("qmc --quartets DIR/quartets.txt --out DIR/tree.nwk", {"quartets.txt:1", "1e308"});
}

TEST_F(LoadersCli, FeatureCsvErrorsNameTheRowAndColumn) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> csvs = {
      {"", {"is empty"}},
      {"body.height\n", {"no shapes"}},
      {"body.height,,body.radius_bottom\n0.5,0.5,0.1\n", {"column 2", "empty column name"}},
      {"body.height,teapot.spout\n0.5,1\n", {"column 2", "unknown containers parameter 'teapot.spout'"}},
      {"body.height,body.height\n0.5,0.5\n", {"column 2", "appears twice"}},
      {"body.height\n0.5\n0.5,0.6\n", {"row 2 (line 3)", "has 2 values, the header has 1"}},
      {"body.height\n0.5\n\n0.5x\n", {"row 2 (line 4)", "column 1", "'0.5x' is not a finite number"}},
      {"body.height\ninf\n", {"row 1", "column 1", "'inf'"}},
      {"body.height\n1e400\n", {"row 1", "column 1", "'1e400'"}},
      {"body.radius_bottom, body.height\n0.1, 7\n", {"row 1 (line 2)", "column 2", "'body.height' = 7"}},
  };
  for (size_t i = 0; i < csvs.size(); ++i) {
    const std::string name = "p" + std::to_string(i) + ".csv";
    write(name, csvs[i].first);
    std::vector<std::string> says = csvs[i].second;
    says.push_back(name);
    expect_refused("features containers --params-csv DIR/" + name + " --out DIR/f.npy --threads 1", says);
  }
}

TEST_F(LoadersCli, ABundleNamingAMissingTextonDictionaryNeverCreatesIt) {
  const std::string missing = path("missing/deep/textons.json");
  bundle("trees", "trees", [&](json& m) { m["features"]["options"]["texton_dictionary"] = missing; });
  write("params.json",
        slurp(fs::path(PROCSPACE_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_params_json/trees.json"));
  expect_refused("encode DIR/trees --params DIR/params.json", {"textons.json", "never created"});
  EXPECT_FALSE(fs::exists(dir_ / "missing"));
}

}  // namespace
