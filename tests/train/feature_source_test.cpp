// The bundle records how its feature inputs were computed (layout and FeatureOptions), so encode can
// recompute them the same way; loading validates that record.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/models/error.hpp"
#include "procspace/train/autoencoder.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::train {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void replace_in(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = slurp(p);
  const size_t at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  std::ofstream(p, std::ios::binary) << s.replace(at, from.size(), to);
}

FeatureOptions one_view() {
  FeatureOptions o;
  o.views = 1;
  o.size = 64;
  return o;
}

TEST(FeatureSource, TrainingDataChecksItsSource) {
  const FeatureSource good{feature_layout("containers", one_view()), one_view()};
  TrainingData data = make_synthetic_data(10, 3, 59, 1);
  data.feature_source = good;
  EXPECT_THROW(data.validate(), ValidationError);  // 59 feature columns, the layout covers 60
}

// A tiny params+features bundle whose 60 features are laid out like a one-view light field.
class FeatureSourceBundle : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    TrainingData data = make_synthetic_data(40, 4, 60, 2);
    data.feature_source = {feature_layout(data.model, one_view()), one_view()};
    TrainOptions o;
    o.pretrain_epochs = 1;
    o.finetune_epochs = 2;
    bundle_ = new Bundle(train_autoencoder(data, o));
  }
  static void TearDownTestSuite() { delete bundle_; }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("procspace_feature_source_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    write_bundle(*bundle_, dir_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  static Bundle* bundle_;
  fs::path dir_;
};
Bundle* FeatureSourceBundle::bundle_ = nullptr;

TEST_F(FeatureSourceBundle, TrainingKeepsTheSourceAndTheManifestRoundTripsIt) {
  ASSERT_TRUE(bundle_->feature_source.options.has_value());
  const Bundle loaded = read_bundle(dir_.string());
  EXPECT_TRUE(same_layout(loaded.feature_source.layout, bundle_->feature_source.layout));
  ASSERT_TRUE(loaded.feature_source.options.has_value());
  const FeatureOptions& o = *loaded.feature_source.options;
  EXPECT_EQ(o.views, 1);
  EXPECT_EQ(o.size, 64);
  EXPECT_EQ(o.shape_context.bins(), 60);
  EXPECT_EQ(o.textons.textons, FeatureOptions{}.textons.textons);
  EXPECT_EQ(feature_options_for_encode(loaded).size, 64);
  EXPECT_FALSE(feature_options_for_encode(loaded).write_texton_dictionary);  // a loader never writes
  EXPECT_NO_THROW(check_feature_layout(loaded, feature_layout(loaded.model, o)));
  FeatureOptions two = o;
  two.views = 2;
  try {
    check_feature_layout(loaded, feature_layout(loaded.model, two));
    ADD_FAILURE() << "a two-view layout was accepted for a one-view bundle";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("feature block 1 is 'view1.shape_context'"), std::string::npos)
        << e.what();
  }
}

TEST_F(FeatureSourceBundle, ParamsOnlyBundlesStoreNoSource) {
  TrainOptions o;
  o.inputs = InputMode::kParams;
  o.pretrain_epochs = 1;
  o.finetune_epochs = 1;
  TrainingData data = make_synthetic_data(20, 4, 60, 3);
  data.feature_source = bundle_->feature_source;
  const Bundle b = train_autoencoder(data, o);
  EXPECT_TRUE(b.feature_source.layout.empty());
  EXPECT_FALSE(b.feature_source.options.has_value());
}

TEST_F(FeatureSourceBundle, LoadRejectsOptionsThatDoNotGiveTheLayout) {
  replace_in(dir_ / "manifest.json", "\"views\": 1", "\"views\": 2");
  try {
    read_bundle(dir_.string());
    ADD_FAILURE() << "inconsistent feature options loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("feature options give 2 blocks"), std::string::npos) << e.what();
  }
}

TEST_F(FeatureSourceBundle, LoadNamesAMissingFeaturesField) {
  replace_in(dir_ / "manifest.json", "\"features\": {", "\"features_\": {");
  try {
    read_bundle(dir_.string());
    ADD_FAILURE() << "a version 2 manifest without 'features' loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("missing field 'features'"), std::string::npos) << e.what();
  }
}

TEST_F(FeatureSourceBundle, VersionOneBundlesLoadWithTheDefaultOptions) {
  replace_in(dir_ / "manifest.json", "\"version\": 2", "\"version\": 1");
  const Bundle v1 = read_bundle(dir_.string());
  EXPECT_TRUE(v1.feature_source.layout.empty());
  EXPECT_EQ(feature_options_for_encode(v1).views, FeatureOptions{}.views);
  // Without a stored layout only the width is checked: 10 default views give 600 features, not 60.
  EXPECT_THROW(check_feature_layout(v1, feature_layout(v1.model, FeatureOptions{})), Error);
  EXPECT_NO_THROW(check_feature_layout(v1, feature_layout(v1.model, one_view())));
}

}  // namespace
}  // namespace procspace::train
