// ModelSpace: a bundle with its procedural model (decode, encode, reconstruction), and the checks that
// refuse a bundle of another spec or a damaged one.
#include "procspace/train/model_space.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "common/random_bundle.hpp"
#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/train/dissimilarity.hpp"

namespace procspace::train {
namespace {

std::string out_dir(const std::string& name) {
  const std::string dir = std::string(PROCSPACE_BINARY_DIR) + "/test_out/model_space/" + name;
  std::filesystem::create_directories(std::filesystem::path(dir).parent_path());
  return dir;
}

TEST(ModelSpace, DecodeEncodeAndReconstruction) {
  const ModelSpace space(testing::make_test_bundle(), "test-bundle");
  const Eigen::VectorXf z = space.box().center();
  const std::vector<double> unit = space.decode_unit(z);
  ASSERT_EQ(unit.size(), space.spec().size());
  for (double u : unit) {
    EXPECT_GE(u, 0.0);
    EXPECT_LE(u, 1.0);
  }
  EXPECT_EQ(unit, space.spec().normalize(space.decode(z)));
  EXPECT_NO_THROW(space.spec().validate(space.decode(z)));
  EXPECT_FALSE(space.generate(space.decode(z)).empty());

  // reconstruct(p): encode, decode, and the differences between p and the decoded model.
  const std::vector<double> p = space.spec().normalize(space.model().preset(space.model().presets()[0].name));
  const Reconstruction r = space.reconstruct(p);
  EXPECT_EQ(r.latent, space.encode_unit(p));
  EXPECT_TRUE(space.box().contains(r.latent));
  EXPECT_EQ(r.unit_params, space.decode_unit(r.latent));
  double sum = 0.0, largest = 0.0;
  size_t worst = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    const double d = std::abs(r.unit_params[i] - p[i]);
    sum += d * d;
    if (d > largest) largest = d, worst = i;
  }
  EXPECT_GT(largest, 0.0);  // random weights do not reproduce a preset
  EXPECT_NEAR(r.rms, std::sqrt(sum / double(p.size())), 1e-12);
  EXPECT_DOUBLE_EQ(r.max_abs, largest);
  EXPECT_EQ(r.worst_param, space.spec()[worst].name);
}

// What a latent point shows has whole parts: every count an integer, no fragment of an optional part, while
// the network's own output has fractions there.
TEST(ModelSpace, DecodedShapesHaveWholeParts) {
  const ModelSpace space(testing::make_test_bundle(), "test-bundle");
  const ParamSpec& spec = space.spec();
  std::vector<Params> presets;
  for (const Preset& preset : space.model().presets()) presets.push_back(space.model().preset(preset.name));
  int fractional = 0;
  const RowMatrixF grid = latent_grid(space.bundle(), 3);
  for (Eigen::Index i = 0; i < grid.rows(); ++i) {
    const Eigen::VectorXf z = grid.row(i).transpose();
    const Params shown = space.decode(z);
    const Eigen::VectorXf unit = decode_params(space.bundle(), z);
    const Params network = spec.denormalize(std::vector<double>(unit.data(), unit.data() + unit.size()));
    EXPECT_EQ(shown, spec.whole_parts(network, presets));
    for (size_t j = 0; j < spec.size(); ++j)
      if (spec[j].prior.kind == ParamPrior::Kind::kCount) {
        EXPECT_EQ(shown[j], std::round(shown[j])) << spec[j].name;
        fractional += network[j] != std::round(network[j]);
      }
  }
  EXPECT_GT(fractional, 0);
}

TEST(ModelSpace, EncodeIsClampedToTheBox) {
  Bundle narrow = testing::make_test_bundle();
  narrow.latent_min.setConstant(-0.01f);
  narrow.latent_max.setConstant(0.01f);
  const ModelSpace space(narrow, "narrow");
  for (const Preset& preset : space.model().presets()) {
    const Eigen::VectorXf z = space.encode_shape(space.model().preset(preset.name));
    EXPECT_TRUE(space.box().contains(z)) << preset.name;
  }
  EXPECT_THROW(space.encode_unit({0.5}), ParamError);
}

TEST(ModelSpace, MismatchedOrDamagedBundlesSayWhatIsWrong) {
  Bundle b = testing::make_test_bundle();
  b.spec_hash = "0123456789abcdef";
  try {
    ModelSpace(b, "stale");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("retrain"), std::string::npos) << e.what();
  }
  const std::string dir = out_dir("damaged_bundle");
  testing::write_test_bundle(dir);
  EXPECT_NO_THROW(ModelSpace::open(dir));
  write_file_atomically(dir + "/weights.bin", "short");
  EXPECT_THROW(ModelSpace::open(dir), Error);
  EXPECT_THROW(ModelSpace::open(out_dir("missing_bundle")), Error);
}

}  // namespace
}  // namespace procspace::train
