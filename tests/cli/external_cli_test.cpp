// --model-file on the command line (issue 19): an external model's failures are one line and leave earlier
// outputs as they were; Blender's Sapling (models/external/sapling) generates, repeatably, and gives
// features; the Geometry Nodes adaptor (models/external/geonodes) describes its example lamp as the shipped
// model file; tiny pipelines run through both.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string>

#include "cli_test_support.hpp"
#include "common/fake_generator.hpp"
#include "procspace/models/mesh_io.hpp"

namespace procspace::test {
namespace {

const std::string kExternal = std::string(PROCSPACE_SOURCE_DIR) + "/models/external";
const std::string kSapling = kExternal + "/sapling/sapling.procspace.json";
const std::string kLamp = kExternal + "/geonodes/lamp.procspace.json";
const std::string kBlender = "blender -b --factory-startup -noaudio --python-exit-code 1 --python ";

// Tiny sizes (as TrainCli's): 8 shapes, a few epochs, 2 folds, 2^3 grids, 2x2 slices of 32-pixel tiles.
const std::string kTinyPipeline =
    " --target 8 --max-iter 1 --threads 2 --epochs 4 --search-epochs 2 --folds 2 --cv-epochs 2 --densities 2 "
    "--latent-grid 2 --yardstick 4 --grid-count 2 --tile 32";

bool blender_installed() {
  return std::system("command -v blender >/dev/null 2>&1") == 0;
}

class ExternalCliTest : public CliTest {
 protected:
  std::string fake_file() const {
    return write_json(dir_ / "fake.procspace.json", fake_model_json("fake", dir_ / "marker", 1, 5.0));
  }
  // A tiny pipeline of the model file into DIR/run: a bundle of its model and every stage's output.
  void expect_tiny_pipeline(const std::string& model_file, const std::string& model_name) const {
    const RunResult r =
        run_procspace("pipeline --model-file " + model_file + kTinyPipeline + " --out " + path("run"));
    ASSERT_EQ(r.code, 0) << r.output;
    const nlohmann::json bundle = nlohmann::json::parse(slurp(dir_ / "run/bundle/manifest.json"));
    EXPECT_EQ(bundle["model"], model_name);
    for (const char* name : {"dataset/features.npy", "baseline/manifest.json", "cv.json", "eval.json"})
      EXPECT_TRUE(fs::is_regular_file(dir_ / "run" / name)) << name;
    for (const char* name : {"reach.png", "grid-slice.png"})
      EXPECT_GT(png_size(dir_ / "run" / name).first, 0) << name;
  }
};

TEST_F(ExternalCliTest, ListsAndDescribesAModelFile) {
  const std::string file = fake_file();
  const RunResult models = run_procspace("models --model-file " + file);
  EXPECT_EQ(models.code, 0) << models.output;
  EXPECT_NE(models.output.find("fake"), std::string::npos) << models.output;
  const SplitResult params = run_procspace_split("params --model-file " + file + " --json");
  ASSERT_EQ(params.code, 0) << params.err;
  const nlohmann::json j = nlohmann::json::parse(params.out);
  EXPECT_EQ(j["model"], "fake");
  EXPECT_EQ(j["params"][0]["prior"]["kind"], "count");
  EXPECT_EQ(j["design_prior"]["presets"], 1);
}

TEST_F(ExternalCliTest, RegistersTheModelFilesOfProcspaceModelPath) {
  fake_file();
  ::setenv("PROCSPACE_MODEL_PATH", ("/nonexistent-but-empty-is-skipped::" + dir_.string()).c_str(), 1);
  const RunResult missing = run_procspace("params fake");
  ::setenv("PROCSPACE_MODEL_PATH", (":" + dir_.string()).c_str(), 1);
  const RunResult r = run_procspace("params fake");
  ::unsetenv("PROCSPACE_MODEL_PATH");
  EXPECT_EQ(missing.code, 2) << missing.output;  // a folder that is not there is named, not skipped
  EXPECT_NE(missing.output.find("$PROCSPACE_MODEL_PATH: '/nonexistent-but-empty-is-skipped' is not a folder"),
            std::string::npos)
      << missing.output;
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("fake (2 parameters"), std::string::npos) << r.output;
}

TEST_F(ExternalCliTest, GeneratesFromAModelFile) {
  const std::string file = fake_file();
  const RunResult r =
      run_procspace("generate --model-file " + file + " --preset big --out " + path("big.glb"));
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("12 triangles"), std::string::npos) << r.output;
}

TEST_F(ExternalCliTest, AFailingGeneratorIsOneLineAndLosesNothing) {
  const std::string file = fake_file();
  write("old.glb", "an earlier result");
  for (const auto& [mode, says] : std::vector<std::pair<int, std::string>>{
           {1, "no reply within 5 s"}, {2, "died twice"}, {3, "garbage reply"}, {4, "fails validation"}}) {
    write("p.json", fmt::format(R"({{"model": "fake", "params": {{"mode": {}, "size": 0.5}}}})", mode));
    expect_refused(
        "generate --model-file DIR/fake.procspace.json --params DIR/p.json --out DIR/old.glb",
        {"fake: generator 'python3' on params [mode=" + std::to_string(mode) + ", size=0.5]", says});
  }
}

// Every failure of the generator in the middle of a multi-shape command: after its progress lines, one line
// saying what failed on which row and params, and the earlier output and the scratch folder as they were.
TEST_F(ExternalCliTest, AGeneratorFailingOnTheThirdShapeLosesNothing) {
  fake_file();
  write("old.npy", "earlier features");
  for (const auto& [mode, says] : std::vector<std::pair<int, std::string>>{
           {1, "no reply within 5 s"}, {2, "died twice"}, {3, "garbage reply"}, {4, "fails validation"}}) {
    write("rows.csv", fmt::format("mode,size\n0,0.5\n0,0.7\n{},0.9\n0,1.1\n", mode));
    const auto before = snapshot(dir_);
    const SplitResult r =
        run_procspace_split("features --model-file " + path("fake.procspace.json") + " --params-csv " +
                            path("rows.csv") + " --views 2 --size 32 --threads 1 --out " + path("old.npy"));
    EXPECT_EQ(r.code, 2) << r.err;
    const size_t at = r.err.find("procspace: ");
    ASSERT_NE(at, std::string::npos) << r.err;
    const std::string error = r.err.substr(at);
    EXPECT_TRUE(is_one_line(error)) << r.err;
    for (const std::string& s :
         {std::string("rows.csv' row 3"), fmt::format("[mode={}, size=0.9]", mode), says})
      EXPECT_NE(error.find(s), std::string::npos) << "want '" << s << "' in: " << error;
    EXPECT_EQ(r.err.substr(0, at).find("procspace"), std::string::npos) << r.err;  // progress only before it
    EXPECT_EQ(snapshot(dir_), before) << "mode " << mode;
  }
}

TEST_F(ExternalCliTest, TheStudyToolsTakeAModelFile) {
  const std::string file = fake_file();
  const RunResult made = run_procspace("study default --model-file " + file + " --out " + path("s.json"));
  ASSERT_EQ(made.code, 0) << made.output;
  EXPECT_NE(slurp(path("s.json")).find("\"model\": \"fake\""), std::string::npos);
  const RunResult read = run_procspace("study validate " + path("s.json") + " --model-file " + file);
  EXPECT_EQ(read.code, 0) << read.output;
  EXPECT_NE(read.output.find("(model fake,"), std::string::npos) << read.output;
  expect_refused("study validate DIR/s.json", {"unknown model \"fake\""});
}

TEST_F(ExternalCliTest, ABadModelFileNamesTheField) {
  nlohmann::json j = fake_model_json("fake", dir_ / "marker");
  j["parameters"][1]["min"] = "small";
  write_json(dir_ / "bad.procspace.json", j);
  expect_refused("params --model-file DIR/bad.procspace.json",
                 {"bad.procspace.json: parameters[1].min: must be a number"});
  fake_file();
  expect_refused("params trees --model-file DIR/fake.procspace.json", {"model excludes --model-file"});
}

TEST_F(ExternalCliTest, SaplingGeneratesTheSameTreeInEveryRunAndGivesFeatures) {
  if (!blender_installed()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  for (const char* out : {"a.glb", "b.glb"}) {
    const RunResult r =
        run_procspace("generate --model-file " + kSapling + " --preset small_maple --out " + path(out));
    ASSERT_EQ(r.code, 0) << r.output;
  }
  // Blender's normals differ in the last bit between runs; the geometry is the same.
  const Mesh a = read_mesh(path("a.glb")), b = read_mesh(path("b.glb"));
  ASSERT_EQ(a.triangles, b.triangles);
  ASSERT_EQ(a.parts, b.parts);
  EXPECT_GT(a.triangle_count(), 10'000u);
  EXPECT_NE(std::find(a.parts.begin(), a.parts.end(), Part::kBark), a.parts.end());
  EXPECT_NE(std::find(a.parts.begin(), a.parts.end(), Part::kLeaf), a.parts.end());
  float position_error = 0.0f, normal_error = 0.0f;
  for (size_t i = 0; i < a.vertex_count(); ++i) {
    position_error = std::max(position_error, (a.positions[i] - b.positions[i]).cwiseAbs().maxCoeff());
    normal_error = std::max(normal_error, (a.normals[i] - b.normals[i]).cwiseAbs().maxCoeff());
  }
  EXPECT_LE(position_error, 1e-5f);
  EXPECT_LE(normal_error, 1e-5f);
  write("shapes.csv", "scale,levels,leaves\n6,2,0\n10,3,10\n14,3,0\n");
  const RunResult f =
      run_procspace("features --model-file " + kSapling + " --params-csv " + path("shapes.csv") +
                    " --views 2 --size 64 --threads 2 --out " + path("f.npy"));
  ASSERT_EQ(f.code, 0) << f.output;
  EXPECT_GT(slurp(path("f.npy")).size(), 128u);
}

TEST_F(ExternalCliTest, SaplingRunsATinyPipeline) {
  if (!blender_installed()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  expect_tiny_pipeline(kSapling, "sapling");
}

// The adaptor turns the example group's inputs and its lamps into the shipped model file, from the builder
// script (so lamp.blend and lamp.procspace.json are what the scripts make).
TEST_F(ExternalCliTest, GeometryNodesAdaptorDescribesTheExampleLampAsShipped) {
  if (!blender_installed()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  const SplitResult built =
      run_split(kBlender + kExternal + "/geonodes/make_lamp.py", "-- " + path("lamp.blend"));
  ASSERT_EQ(built.code, 0) << built.err;
  const std::string adaptor = kBlender + kExternal + "/geonodes/geonodes.py";
  const SplitResult described = run_split(
      adaptor, "-- describe " + path("lamp.blend") + " Lamp " + path("lamp.procspace.json") + " --name lamp");
  ASSERT_EQ(described.code, 0) << described.err;
  const nlohmann::json ours = nlohmann::json::parse(slurp(path("lamp.procspace.json")));
  const nlohmann::json shipped = nlohmann::json::parse(slurp(kLamp));
  EXPECT_EQ(ours["parameters"], shipped["parameters"]);
  EXPECT_EQ(ours["presets"], shipped["presets"]);
  ASSERT_EQ(ours["parameters"].size(), 11u);
  EXPECT_EQ(ours["parameters"][2]["name"], "base_sides");  // an Int input: a count
  EXPECT_EQ(ours["parameters"][2]["prior"]["kind"], "count");
  EXPECT_EQ(ours["presets"].size(), 6u);
  // Its generator serves the copy it was described from: generate gives the shipped file's mesh.
  for (const auto& [file, out] :
       {std::pair{path("lamp.procspace.json"), path("a.glb")}, {kLamp, path("b.glb")}})
    ASSERT_EQ(run_procspace("generate --model-file " + file + " --preset desk_lamp --out " + out).code, 0);
  const Mesh a = read_mesh(path("a.glb")), b = read_mesh(path("b.glb"));
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.parts, b.parts);
  for (Part part : {Part::kBase, Part::kRod, Part::kBody})
    EXPECT_NE(std::find(a.parts.begin(), a.parts.end(), part), a.parts.end());
  // Refusals: one line on stderr naming what is wrong, and no model file written.
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {" Chair DIR/x.json", "no Geometry Nodes group 'Chair' (it has: ['Lamp'])"},
           {" Lamp DIR/x.json --hold Colour",
            "--hold names inputs the group 'Lamp' does not have: ['Colour']"}}) {
    std::string tail = args;
    tail.replace(tail.find("DIR/"), 4, path("") + "/");
    const SplitResult r = run_split(adaptor, "-- describe " + path("lamp.blend") + tail);
    EXPECT_EQ(r.code, 1);
    EXPECT_TRUE(is_one_line(r.err)) << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(path("x.json")));
  }
}

// Vector and Boolean inputs (tests/models/data/make_boxy.py): three parameters and a count, read from the
// object's modifier and set in the generator's; an unbounded Int input is refused unless held.
TEST_F(ExternalCliTest, GeometryNodesAdaptorTakesVectorsAndBooleansAndHoldsUnboundedInputs) {
  if (!blender_installed()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  const SplitResult built =
      run_split(kBlender + std::string(PROCSPACE_SOURCE_DIR) + "/tests/models/data/make_boxy.py",
                "-- " + path("boxy.blend"));
  ASSERT_EQ(built.code, 0) << built.err;
  const std::string describe = kBlender + kExternal + "/geonodes/geonodes.py -- describe " +
                               path("boxy.blend") + " Boxy " + path("boxy.procspace.json");
  const SplitResult unbounded = run_split(describe, "");
  EXPECT_EQ(unbounded.code, 1);
  EXPECT_TRUE(is_one_line(unbounded.err)) << unbounded.err;
  EXPECT_NE(unbounded.err.find("input 'Seed' has no finite range"), std::string::npos) << unbounded.err;
  const SplitResult held = run_split(describe, "--hold Seed");
  ASSERT_EQ(held.code, 0) << held.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(path("boxy.procspace.json")));
  ASSERT_EQ(j["parameters"].size(), 4u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(j["parameters"][i]["name"], std::string("offset_") + "xyz"[i]);
    EXPECT_EQ(j["parameters"][i]["min"], -1.0);
  }
  EXPECT_EQ(j["parameters"][3]["name"], "tall");
  EXPECT_EQ(j["parameters"][3]["prior"]["kind"], "count");
  EXPECT_EQ(j["presets"][0]["values"],
            nlohmann::json({{"offset_x", 0.5}, {"offset_y", 0.0}, {"offset_z", -0.5}, {"tall", 1.0}}));
  ASSERT_EQ(run_procspace("generate --model-file " + path("boxy.procspace.json") +
                          " --preset tall_box --out " + path("box.glb"))
                .code,
            0);
  // Blender's (x, y, z) is glTF's (x, z, -y): the cube of 1 x 1 x 3 moved by (0.5, 0, -0.5).
  const auto [lo, hi] = read_mesh(path("box.glb")).bounds();
  EXPECT_NEAR(lo.x(), 0.0f, 1e-5f);
  EXPECT_NEAR(hi.x(), 1.0f, 1e-5f);
  EXPECT_NEAR(lo.y(), -2.0f, 1e-5f);
  EXPECT_NEAR(hi.y(), 1.0f, 1e-5f);
}

TEST_F(ExternalCliTest, TheExampleNodeGroupRunsATinyPipeline) {
  if (!blender_installed()) GTEST_SKIP() << "blender is not installed (scripts/setup installs it)";
  expect_tiny_pipeline(kLamp, "lamp");
  write("lamps.csv", "stem_height,arm_reach,shade_sides\n0.3,0,4\n1.2,0.4,32\n");
  const RunResult f = run_procspace("features --model-file " + kLamp + " --params-csv " + path("lamps.csv") +
                                    " --views 2 --size 64 --threads 2 --out " + path("f.npy"));
  ASSERT_EQ(f.code, 0) << f.output;
}

}  // namespace
}  // namespace procspace::test
