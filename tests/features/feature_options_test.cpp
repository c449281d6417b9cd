// The layout FeatureOptions give each model, and their JSON form (what datasets and bundles store).
#include "procspace/features/feature_options.hpp"

#include <gtest/gtest.h>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/models/error.hpp"

namespace procspace {
namespace {

TEST(FeatureOptions, LayoutFollowsTheModelAndTheOptions) {
  FeatureOptions o;
  o.views = 3;
  const auto containers = feature_layout("containers", o);
  ASSERT_EQ(containers.size(), 3u);
  EXPECT_EQ(containers[2].name, "view2.shape_context");
  EXPECT_EQ(containers[2].offset, 2u * o.shape_context.bins());
  // The extractor (its renderer is made on first use only) has the same layout.
  EXPECT_TRUE(same_layout(make_feature_extractor("containers", o)->layout(), containers));
  // Trees are frontal: the paper's 2D path unless the light field is asked for.
  o.textons.textons = 16;
  const auto front = feature_layout("trees", o);
  ASSERT_EQ(front.size(), 2u);
  EXPECT_EQ(front[0].name, "front.shape_context");
  EXPECT_EQ(front[1].name, "front.textons");
  EXPECT_EQ(front[1].offset, static_cast<size_t>(o.shape_context.bins()));
  EXPECT_EQ(front[1].size, 16u);
  o.tree_features = TreeFeatures::kLightField;
  EXPECT_TRUE(same_layout(feature_layout("trees", o), containers));
  EXPECT_FALSE(uses_front_render("trees", o));
  o.tree_features = TreeFeatures::kFrontRender;
  EXPECT_TRUE(uses_front_render("trees", o));
  EXPECT_FALSE(uses_front_render("containers", o));
}

TEST(FeatureOptions, JsonRoundTripsEveryStoredOption) {
  FeatureOptions o;
  o.views = 4;
  o.size = 96;
  o.tree_features = TreeFeatures::kLightField;
  o.texton_training_shapes = 5;
  o.texton_dictionary = "textons.json";
  o.shape_context.points = 80;
  o.shape_context.outer_radius = 1.5;
  o.textons.textons = 20;
  o.textons.seed = 99;
  o.front_supersample = 3;
  o.front_points = 150;
  const FeatureSource source{feature_layout("trees", o), o};
  const FeatureSource back = feature_source_from_json(to_json(source), "test");
  EXPECT_TRUE(same_layout(back.layout, source.layout));
  ASSERT_TRUE(back.options.has_value());
  EXPECT_EQ(to_json(*back.options), to_json(o));
  EXPECT_EQ(back.options->views, 4);
  EXPECT_EQ(back.options->tree_features, TreeFeatures::kLightField);
  EXPECT_EQ(back.options->textons.seed, 99u);
  EXPECT_DOUBLE_EQ(back.options->shape_context.outer_radius, 1.5);
  EXPECT_EQ(back.options->front_supersample, 3);
  EXPECT_EQ(back.options->front_points, 150);
  EXPECT_FALSE(feature_source_from_json(to_json(FeatureSource{source.layout, {}}), "test").options);
}

TEST(FeatureOptions, FilesWithoutTheFrontRenderFieldsReadAsTheyWereComputed) {
  // Datasets and bundles written before the front render was supersampled: 1x, the views' points.
  nlohmann::json j = to_json(FeatureOptions{});
  j.erase("front_supersample");
  j.erase("front_points");
  j["shape_context"]["points"] = 90;
  const FeatureOptions old = feature_options_from_json(j, "old");
  EXPECT_EQ(old.front_supersample, 1);
  EXPECT_EQ(old.front_points, 90);
  EXPECT_EQ(FeatureOptions{}.front_supersample, 2);
  EXPECT_EQ(FeatureOptions{}.front_points, 300);
  FeatureOptions bad;
  bad.front_supersample = 5;
  EXPECT_THROW(bad.validate(), Error);
  bad = FeatureOptions{};
  bad.front_points = 1;
  EXPECT_THROW(bad.validate(), Error);
}

TEST(FeatureOptions, JsonReadersNameTheBadField) {
  nlohmann::json j = to_json(FeatureOptions{});
  j["tree_features"] = "side";
  EXPECT_THROW(feature_options_from_json(j, "m"), FormatError);
  j = to_json(FeatureOptions{});
  j["textons"].erase("seed");
  try {
    feature_options_from_json(j, "m");
    ADD_FAILURE() << "options without textons.seed were read";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("m textons: missing field 'seed'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(feature_layout_from_json(nlohmann::json::object(), "m"), FormatError);
  EXPECT_THROW(
      feature_layout_from_json(nlohmann::json::parse(R"([{"name": "a", "offset": -1, "size": 2}])"), "m"),
      FormatError);
}

TEST(FeatureSource, ValidateNamesWhatDoesNotFit) {
  FeatureOptions o;
  o.views = 1;
  const FeatureSource good{feature_layout("containers", o), o};
  EXPECT_NO_THROW(good.validate("containers", 60));
  EXPECT_THROW(good.validate("containers", 61), ValidationError);
  FeatureSource gap = good;
  gap.layout[0].offset = 1;
  EXPECT_THROW(gap.validate("containers", 60), ValidationError);
  FeatureSource other = good;
  other.options->views = 2;
  try {
    other.validate("containers", 60);
    ADD_FAILURE() << "options giving another layout were accepted";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("feature options give 2 blocks"), std::string::npos) << e.what();
  }
  EXPECT_THROW((FeatureSource{{}, o}.validate("containers", 60)), ValidationError);
}

}  // namespace
}  // namespace procspace
