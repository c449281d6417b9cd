#include "procspace/train/latent_quality.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "common/random_bundle.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/sampler.hpp"
#include "procspace/train/dissimilarity.hpp"

namespace procspace::train {
namespace {

// Cheap features: one light-field view of 32 pixels.
FeatureOptions tiny_features() {
  FeatureOptions o;
  o.views = 1;
  o.size = 32;
  return o;
}

// An untrained params+features Containers bundle (random weights) whose features are tiny_features().
Bundle tiny_bundle(uint64_t seed = 3) {
  const ParamSpec& spec = model("containers").spec();
  Bundle b;
  b.model = "containers";
  b.spec_hash = spec.hash();
  b.feature_source.layout = feature_layout("containers", tiny_features());
  b.feature_source.options = tiny_features();
  int width = 0;
  for (const FeatureBlock& block : b.feature_source.layout) width += static_cast<int>(block.size);
  b.architecture = Architecture::from_input(static_cast<int>(spec.size()), width, 3);
  procspace::testing::fill_random_weights(b, seed);
  return b;
}

LatentQualityOptions tiny_options() {
  LatentQualityOptions o;
  o.features = tiny_features();
  o.grid = 2;
  o.yardstick = 5;
  o.uniform_reach_shapes = 7;  // the yardstick's 5 and 2 more
  o.prior_draws = 3;
  return o;
}

std::vector<double> unit_of(const RowMatrixF& m, Eigen::Index row) {
  return {m.row(row).data(), m.row(row).data() + m.cols()};
}

TEST(LatentQuality, MedianOfOddAndEvenCounts) {
  EXPECT_EQ(median({3, 1, 2}), 2.0);
  EXPECT_EQ(median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(median({}), 0.0);
  EXPECT_EQ(median_pairwise_distance({{1.0f, 0.0f}}), 0.0);
  // Pairs (0,1) 5, (0,2) 0, (1,2) 5.
  EXPECT_EQ(median_pairwise_distance({{0.0f, 0.0f}, {3.0f, 4.0f}, {0.0f, 0.0f}}), 5.0);
  EXPECT_EQ(feature_distance({1.0f, 1.0f}, {4.0f, 5.0f}), 5.0);
  EXPECT_THROW(feature_distance({1.0f}, {1.0f, 2.0f}), Error);
}

TEST(LatentQuality, OptionsAreChecked) {
  LatentQualityOptions o = tiny_options();
  o.grid = 1;
  EXPECT_THROW(o.validate(), Error);
  o = tiny_options();
  o.yardstick = 1;
  EXPECT_THROW(o.validate(), Error);
  EXPECT_THROW(latent_quality_reference("no such model", tiny_options()), ParamError);
}

// Reach, round trip and unit recomputed by brute force: one extractor, shape by shape, the grid built here,
// decoded shapes with whole parts (ParamSpec::whole_parts, the presets as exemplars), Euclidean feature
// distances as in eq. 7.
TEST(LatentQuality, EqualsABruteForceRecomputation) {
  const Bundle b = tiny_bundle();
  const LatentQualityOptions o = tiny_options();
  const LatentQualityReference ref = latent_quality_reference("containers", o);
  const LatentQuality q = latent_quality(b, ref, o);

  const ProceduralModel& m = model("containers");
  const auto extractor = make_feature_extractor("containers", o.features);
  auto features = [&](const Params& raw) { return extractor->extract(m.generate(raw)); };
  ASSERT_EQ(q.presets.size(), m.presets().size());
  EXPECT_EQ(q.grid_shapes, 8);

  // The 2^3 grid: every corner of the latent box, axis 0 fastest.
  RowMatrixF corners(8, 3);
  for (int i = 0; i < 8; ++i)
    for (int k = 0; k < 3; ++k) corners(i, k) = (i >> k) & 1 ? b.latent_max(k) : b.latent_min(k);
  const RowMatrixF corner_unit = decode_params(b, corners);
  std::vector<std::vector<float>> grid;
  std::vector<Params> presets;
  for (const Preset& preset : m.presets()) presets.push_back(m.preset(preset.name));
  const auto design = [&](const RowMatrixF& unit, Eigen::Index i) {
    return m.spec().whole_parts(m.spec().denormalize(unit_of(unit, i)), presets);
  };
  for (int i = 0; i < 8; ++i) grid.push_back(features(design(corner_unit, i)));

  // Round trips: all presets encoded at once, as `procspace encode` computes each.
  std::vector<Params> raw;
  RowMatrixF p(static_cast<Eigen::Index>(m.presets().size()), b.architecture.param_dim);
  RowMatrixF f(p.rows(), b.architecture.feature_dim);
  for (size_t i = 0; i < m.presets().size(); ++i) {
    raw.push_back(m.preset(m.presets()[i].name));
    const std::vector<double> u = m.spec().normalize(raw.back());
    for (size_t j = 0; j < u.size(); ++j) p(Eigen::Index(i), Eigen::Index(j)) = float(u[j]);
    const std::vector<float> fi = features(raw.back());
    for (size_t j = 0; j < fi.size(); ++j) f(Eigen::Index(i), Eigen::Index(j)) = fi[j];
  }
  const RowMatrixF codes = encode(b, p, f);
  const RowMatrixF trips = decode_params(b, codes);

  for (size_t i = 0; i < q.presets.size(); ++i) {
    const PresetQuality& got = q.presets[i];
    EXPECT_EQ(got.preset, m.presets()[i].name);
    const std::vector<float> preset = features(raw[i]);
    std::vector<double> to_uniform;
    for (int s = 0; s < 7; ++s) {
      const Params u = m.spec().denormalize(unit_params_from_seed(o.seed + uint64_t(s), m.spec().size()));
      to_uniform.push_back(feature_distance(preset, features(u)));
    }
    std::vector<double> yardstick(to_uniform.begin(), to_uniform.begin() + 5);
    std::sort(yardstick.begin(), yardstick.end());
    const double unit = yardstick[2];  // median of 5
    EXPECT_EQ(got.unit, unit) << got.preset;
    EXPECT_EQ(got.uniform_reach, *std::min_element(to_uniform.begin(), to_uniform.end()) / unit);

    double nearest = std::numeric_limits<double>::infinity();
    int nearest_index = -1;
    for (int g = 0; g < 8; ++g) {
      const double d = feature_distance(preset, grid[size_t(g)]);
      if (d < nearest) nearest = d, nearest_index = g;
    }
    EXPECT_EQ(got.reach, nearest / unit) << got.preset;
    EXPECT_EQ(got.nearest, nearest_index) << got.preset;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(got.nearest_code[size_t(k)], corners(nearest_index, k));

    for (int k = 0; k < 3; ++k) EXPECT_EQ(got.code[size_t(k)], codes(Eigen::Index(i), k));
    const double trip = feature_distance(preset, features(design(trips, Eigen::Index(i))));
    EXPECT_EQ(got.round_trip, trip / unit) << got.preset;
  }
  EXPECT_GT(q.grid_variety, 0.0);
  EXPECT_GT(q.prior_variety, 0.0);
  EXPECT_EQ(q.variety_ratio(), q.grid_variety / q.prior_variety);
}

// A decoder that returns the first preset everywhere: that preset is reached and round-trips at 0, every
// other preset sits at its distance to the first in its own unit, and the grid has no variety.
TEST(LatentQuality, ADecoderOfOnePresetReachesItExactly) {
  Bundle b = tiny_bundle();
  const ProceduralModel& m = model("containers");
  const std::vector<double> u = m.spec().normalize(m.preset(m.presets()[0].name));
  DenseLayer& out = b.decoder[2];
  out.weight.setZero();
  for (size_t j = 0; j < u.size(); ++j) {
    const auto k = static_cast<Eigen::Index>(j);
    out.bias(k) = (static_cast<float>(u[j]) - b.input_mean(k)) / b.input_scale(k);
  }
  const LatentQualityOptions o = tiny_options();
  const LatentQualityReference ref = latent_quality_reference("containers", o);
  const LatentQuality q = latent_quality(b, ref, o);
  ASSERT_GE(q.presets.size(), 2u);
  EXPECT_NEAR(q.presets[0].reach, 0.0, 1e-6);
  EXPECT_NEAR(q.presets[0].round_trip, 0.0, 1e-6);
  EXPECT_NEAR(q.grid_variety, 0.0, 1e-6);
  for (size_t i = 1; i < q.presets.size(); ++i) {
    const double d = feature_distance(ref.preset_features[i], ref.preset_features[0]);
    EXPECT_NEAR(q.presets[i].reach, d / ref.unit[i], 1e-4) << q.presets[i].preset;
    EXPECT_NEAR(q.presets[i].round_trip, d / ref.unit[i], 1e-4) << q.presets[i].preset;
  }
}

TEST(LatentQuality, IsDeterministicAndChecksTheModel) {
  const Bundle b = tiny_bundle();
  const LatentQualityOptions o = tiny_options();
  const LatentQuality first = latent_quality(b, latent_quality_reference("containers", o), o);
  const LatentQuality again = latent_quality(b, latent_quality_reference("containers", o), o);
  ASSERT_EQ(first.presets.size(), again.presets.size());
  for (size_t i = 0; i < first.presets.size(); ++i) {
    EXPECT_EQ(first.presets[i].reach, again.presets[i].reach);
    EXPECT_EQ(first.presets[i].round_trip, again.presets[i].round_trip);
  }
  EXPECT_EQ(first.grid_variety, again.grid_variety);
  EXPECT_EQ(first.prior_variety, again.prior_variety);
  LatentQualityReference trees;
  trees.model = "trees";
  EXPECT_THROW(latent_quality(b, trees, o), Error);
}

}  // namespace
}  // namespace procspace::train
