// Dataset folders: save/load round trip and damaged manifests name the bad field.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/dataset.hpp"

namespace procspace {
namespace {

namespace fs = std::filesystem;

// Three rows of the registered containers model (the loader checks model, spec hash and width against it).
Dataset small_dataset() {
  const ParamSpec& spec = model("containers").spec();
  Dataset d;
  d.model = "containers";
  d.spec_hash = spec.hash();
  d.seed = 42;
  d.sample_seeds = {7, 8, 9};
  d.energies = {0.5, 0.3, 0.25};
  d.w = 0.5;
  d.converged = true;
  d.pool_size = 5;
  d.feature_source.layout = {{"view0.shape_context", 0, 2}, {"view1.shape_context", 2, 2}};
  d.ctree_newick = "((0,1),2,(3,4));";
  d.selected_leaves = {0, 2, 4};
  d.params = {3, spec.size(), {}};
  for (size_t i = 0; i < 3 * spec.size(); ++i) d.params.data.push_back(float(i % 5) / 4.0f);
  d.features = {3, 4, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}};
  return d;
}

std::string temp_dir(const std::string& name) {
  const fs::path p = fs::path(PROCSPACE_BINARY_DIR) / "test_out" / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p.string();
}

std::string load_error(const std::string& dir, const std::string& hash = "") {
  try {
    load_dataset(dir, hash);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

void edit_manifest(const std::string& dir, const std::function<void(nlohmann::json&)>& edit) {
  const std::string path = dir + "/manifest.json";
  nlohmann::json m = nlohmann::json::parse(read_file(path));
  edit(m);
  write_file_atomically(path, m.dump());
}

TEST(Dataset, RoundTrip) {
  const std::string dir = temp_dir("dataset_round_trip");
  const Dataset d = small_dataset();
  save_dataset(d, dir);
  const Dataset back = load_dataset(dir, d.spec_hash);
  EXPECT_EQ(back.model, d.model);
  EXPECT_EQ(back.seed, d.seed);
  EXPECT_EQ(back.sample_seeds, d.sample_seeds);
  EXPECT_EQ(back.energies, d.energies);
  EXPECT_EQ(back.iterations(), 3u);
  EXPECT_EQ(back.converged, true);
  EXPECT_EQ(back.ctree_newick, d.ctree_newick);
  EXPECT_EQ(back.selected_leaves, d.selected_leaves);
  EXPECT_EQ(back.params.data, d.params.data);
  EXPECT_EQ(back.features.data, d.features.data);
  ASSERT_EQ(back.feature_source.layout.size(), 2u);
  EXPECT_EQ(back.feature_source.layout[1].name, "view1.shape_context");
  EXPECT_EQ(back.feature_source.layout[1].offset, 2u);
  EXPECT_FALSE(back.feature_source.options.has_value());  // this layout has no options that give it
  // Overwriting leaves no temp siblings behind.
  save_dataset(d, dir);
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir).parent_path()))
    entries += e.path().filename().string().find("dataset_round_trip") != std::string::npos;
  EXPECT_EQ(entries, 1u);
}

// The feature options are stored, never inferred; a version 1 manifest (none stored) reads the defaults
// every version 1 writer used, when they give its layout.
TEST(Dataset, FeatureOptionsRoundTripAndVersionOneReadsTheDefaults) {
  const std::string dir = temp_dir("dataset_feature_options");
  Dataset d = small_dataset();
  FeatureOptions o;
  o.views = 1;
  o.size = 64;
  o.shape_context.radial_bins = 1;
  o.shape_context.angular_bins = 4;  // one block of 4: the dataset's 4 feature columns
  d.feature_source = {feature_layout(d.model, o), o};
  save_dataset(d, dir);
  const Dataset back = load_dataset(dir);
  ASSERT_TRUE(back.feature_source.options.has_value());
  EXPECT_EQ(back.feature_source.options->size, 64);
  EXPECT_EQ(back.feature_source.options->shape_context.angular_bins, 4);
  EXPECT_TRUE(same_layout(back.feature_source.layout, d.feature_source.layout));

  edit_manifest(dir, [](nlohmann::json& m) { m["feature_options"]["views"] = 2; });
  EXPECT_NE(load_error(dir).find("feature options give 2 blocks"), std::string::npos) << load_error(dir);
  edit_manifest(dir, [](nlohmann::json& m) {
    m["version"] = 1;
    m.erase("feature_options");
  });
  EXPECT_FALSE(load_dataset(dir).feature_source.options.has_value());  // FeatureOptions{} gives 10 blocks

  d.features = {3, 600, std::vector<float>(3 * 600, 0.5f)};
  d.feature_source = {feature_layout(d.model, FeatureOptions{}), FeatureOptions{}};
  save_dataset(d, dir);
  edit_manifest(dir, [](nlohmann::json& m) {
    m["version"] = 1;
    m.erase("feature_options");
  });
  const Dataset v1 = load_dataset(dir);
  ASSERT_TRUE(v1.feature_source.options.has_value());
  EXPECT_EQ(v1.feature_source.options->views, FeatureOptions{}.views);
}

TEST(Dataset, DamagedManifestsNameTheField) {
  const std::string dir = temp_dir("dataset_damaged");
  const auto fresh = [&] { save_dataset(small_dataset(), dir); };
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m["version"] = 99; });
  EXPECT_NE(load_error(dir).find("'version'"), std::string::npos) << load_error(dir);
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m.erase("energies"); });
  EXPECT_NE(load_error(dir).find("'energies'"), std::string::npos) << load_error(dir);
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m["rows"] = 4; });
  EXPECT_NE(load_error(dir).find("'rows'"), std::string::npos) << load_error(dir);
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m["seed"] = "x"; });
  EXPECT_NE(load_error(dir).find("'seed'"), std::string::npos) << load_error(dir);
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m["feature_count"] = 5; });
  EXPECT_NE(load_error(dir).find("'feature_count'"), std::string::npos) << load_error(dir);
  fresh();
  edit_manifest(dir, [](nlohmann::json& m) { m["ctree"] = "((0,1),2"; });
  EXPECT_NE(load_error(dir).find("'ctree'"), std::string::npos) << load_error(dir);
  fresh();
  EXPECT_THROW(load_dataset(dir, "ffffffffffffffff"), ParamError);
  EXPECT_NE(load_error(dir, "ffffffffffffffff").find("'spec_hash'"), std::string::npos);
  write_file_atomically(dir + "/manifest.json", "{ not json");
  EXPECT_THROW(load_dataset(dir), FormatError);
}

// Expects load_dataset to throw E naming `needle`, and the manifest to be byte-identical afterwards.
template <typename E>
void expect_refused(const std::string& dir, const std::string& needle) {
  const std::string before = read_file(dir + "/manifest.json");
  try {
    load_dataset(dir);
    ADD_FAILURE() << "dataset loaded; expected an error naming " << needle;
  } catch (const E& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(dir + "/manifest.json"), before);
}

TEST(Dataset, ManifestsOfAnotherModelOrKindAreRefused) {
  const std::string dir = temp_dir("dataset_foreign");
  const auto edited = [&](const std::function<void(nlohmann::json&)>& edit) {
    save_dataset(small_dataset(), dir);
    edit_manifest(dir, edit);
  };
  edited([](nlohmann::json& m) { m["model"] = "teapots"; });
  expect_refused<FormatError>(dir, "'model'");
  edited([](nlohmann::json& m) { m["model"] = "trees"; });  // containers rows labelled as the other model
  expect_refused<FormatError>(dir, "'spec_hash'");
  edited([](nlohmann::json& m) { m["spec_hash"] = "0123456789abcdef"; });  // no expected hash given
  expect_refused<FormatError>(dir, "'spec_hash'");
  edited([](nlohmann::json& m) { m["param_count"] = 2; });
  expect_refused<FormatError>(dir, "'param_count'");
  edited([](nlohmann::json& m) { m["format"] = "procspace-bundle"; });
  expect_refused<FormatError>(dir, "bundle, not a dataset");
  edited([](nlohmann::json& m) { m.erase("format"); });
  expect_refused<FormatError>(dir, "'format'");
  edited([](nlohmann::json& m) { m["feature_layout"] = nlohmann::json::array(); });
  expect_refused<FormatError>(dir, "'feature_layout'");
}

TEST(Dataset, IntegersAreRangeCheckedAndJsonIsStrict) {
  const std::string dir = temp_dir("dataset_integers");
  const auto edited = [&](const std::function<void(nlohmann::json&)>& edit) {
    save_dataset(small_dataset(), dir);
    edit_manifest(dir, edit);
  };
  edited([](nlohmann::json& m) { m["rows"] = 12.5; });
  expect_refused<FormatError>(dir, "'rows'");
  edited([](nlohmann::json& m) { m["version"] = 4294967297ull; });  // 2^32 + 1: an int cast reads 1
  expect_refused<FormatError>(dir, "'version'");
  edited([](nlohmann::json& m) { m["sample_seeds"][0] = -1; });
  expect_refused<FormatError>(dir, "'sample_seeds'");
  edited([](nlohmann::json& m) { m["selected_leaves"][1] = 2.5; });
  expect_refused<FormatError>(dir, "'selected_leaves'");
  save_dataset(small_dataset(), dir);
  std::string text = read_file(dir + "/manifest.json");
  write_file_atomically(dir + "/manifest.json", "{\"seed\": 1, " + text.substr(text.find('{') + 1));
  expect_refused<FormatError>(dir, "'seed' is given twice");
  write_file_atomically(dir + "/manifest.json", "{\"w\": 1e400, " + text.substr(text.find('{') + 1));
  expect_refused<FormatError>(dir, "'w'");
}

TEST(Dataset, NanFeaturesAndBadParamsAreRejected) {
  const std::string dir = temp_dir("dataset_nan");
  save_dataset(small_dataset(), dir);
  NpyArray f = small_dataset().features;
  f.at(1, 2) = std::nanf("");
  write_npy(f, dir + "/features.npy");
  EXPECT_THROW(load_dataset(dir), FormatError);
  Dataset d = small_dataset();
  d.params.at(0, 1) = 1.5f;
  EXPECT_THROW(save_dataset(d, temp_dir("dataset_bad_params")), ValidationError);
  d = small_dataset();
  d.selected_leaves[0] = 9;
  EXPECT_THROW(d.validate(), ValidationError);
}

TEST(Dataset, MissingFolderIsAnIoError) {
  EXPECT_THROW(load_dataset(temp_dir("dataset_missing")), IoError);
}

}  // namespace
}  // namespace procspace
