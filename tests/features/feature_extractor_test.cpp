#include "procspace/features/feature_extractor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "procspace/features/renderer.hpp"
#include "procspace/features/shape_context.hpp"
#include "procspace/models/geometry.hpp"

namespace procspace {
namespace {

bool have_renderer() {
  static const bool ok = [] {
    try {
      return make_offscreen_renderer() != nullptr;
    } catch (const Error&) {
      return false;
    }
  }();
  return ok;
}

#define REQUIRE_RENDERER() \
  if (!have_renderer()) GTEST_SKIP() << "no OSMesa context can be made here"

std::string temp_path(const std::string& name) {
  return (std::filesystem::path(PROCSPACE_BINARY_DIR) / ("feature_extractor_test_" + name)).string();
}

FeatureOptions test_options() {
  FeatureOptions o;
  o.texton_training_shapes = 6;  // a smaller training set keeps the test quick
  o.texton_dictionary = temp_path("textons.json");
  return o;
}

// A box of w x h x d with a thinner box on top: asymmetric in every view.
Mesh test_mesh(float w, float h, float d) {
  Mesh m;
  add_hexahedron({Eigen::Vector3f(0, 0, 0), {0, 0, -d}, {w, 0, -d}, {w, 0, 0}},
                 {Eigen::Vector3f(0, h, 0), {0, h, -d}, {w, h, -d}, {w, h, 0}}, Part::kBody, m);
  const float t = 0.3f * w;
  add_hexahedron({Eigen::Vector3f(0, h, 0), {0, h, -t}, {t, h, -t}, {t, h, 0}},
                 {Eigen::Vector3f(0, 2 * h, 0), {0, 2 * h, -t}, {t, 2 * h, -t}, {t, 2 * h, 0}}, Part::kHandle,
                 m);
  return m;
}

Mesh scaled(Mesh m, float s) {
  for (auto& p : m.positions) p *= s;
  return m;
}

void expect_finite(const std::vector<float>& f) {
  for (size_t i = 0; i < f.size(); ++i) ASSERT_TRUE(std::isfinite(f[i])) << "feature " << i;
}

TEST(FeatureExtractor, LayoutSumsToTheVectorSize) {
  REQUIRE_RENDERER();
  const FeatureOptions o = test_options();
  FeatureOptions lf = o;
  lf.tree_features = TreeFeatures::kLightField;
  for (auto [name, options, expected] :
       {std::tuple{"containers", o, 600u}, std::tuple{"trees", o, 92u}, std::tuple{"trees", lf, 600u}}) {
    auto e = make_feature_extractor(name, options);
    EXPECT_EQ(e->model(), name);
    EXPECT_EQ(e->size(), expected) << name;
    size_t offset = 0;
    for (const FeatureBlock& b : e->layout()) {
      EXPECT_EQ(b.offset, offset) << b.name;
      offset += b.size;
    }
    EXPECT_EQ(offset, e->size());
    const std::vector<float> f = e->extract(test_mesh(1, 2, 1));
    EXPECT_EQ(f.size(), e->size());
    expect_finite(f);
  }
  auto trees = make_feature_extractor("trees", o);
  EXPECT_EQ(trees->layout()[0].name, "front.shape_context");
  EXPECT_EQ(trees->layout()[1].name, "front.textons");
  EXPECT_THROW(make_feature_extractor("teapots", o), ParamError);
}

TEST(FeatureExtractor, IsDeterministicAndSizeInvariant) {
  REQUIRE_RENDERER();
  for (const char* name : {"containers", "trees"}) {
    auto e = make_feature_extractor(name, test_options());
    const Mesh m = test_mesh(1.0f, 1.5f, 0.6f);
    const auto f = e->extract(m);
    EXPECT_EQ(f, e->extract(m)) << name;
    const float other = e->distance(f, e->extract(test_mesh(1.0f, 0.4f, 1.0f)));
    for (float s : {2.0f, 0.5f}) {
      const float d = e->distance(f, e->extract(scaled(m, s)));
      EXPECT_LT(d, 0.02f * e->layout().size()) << name << " scaled by " << s;
      EXPECT_LT(d, 0.1f * other) << name << " scaled by " << s;
    }
  }
}

TEST(FeatureExtractor, TheFrontSilhouetteUsesItsOwnPointsAndTheViewsTheirs) {
  REQUIRE_RENDERER();
  FeatureOptions o = test_options();
  o.shape_context.points = 40;
  o.front_points = 120;
  const Mesh m = test_mesh(1.0f, 1.5f, 0.6f);
  for (const char* name : {"trees", "containers"}) {
    SCOPED_TRACE(name);
    auto e = make_feature_extractor(name, o);
    const FeatureImages images = e->render(m);
    const std::vector<float> f = e->describe(images);
    ShapeContextOptions sc = o.shape_context;
    if (std::string(name) == "trees") sc.points = o.front_points;
    const std::vector<float> first = shape_context(images.silhouettes[0], sc);
    EXPECT_EQ(std::vector<float>(f.begin(), f.begin() + static_cast<long>(first.size())), first);
    ShapeContextOptions other = sc;
    other.points = sc.points == 40 ? 120 : 40;
    EXPECT_NE(shape_context(images.silhouettes[0], other), first);
  }
}

TEST(FeatureExtractor, DegenerateShapesGiveFiniteFeatures) {
  REQUIRE_RENDERER();
  Mesh flat;
  add_quad({0, 0, 0}, {1, 0, 0}, {1, 0, -1}, {0, 0, -1}, Part::kPanel, flat);
  for (const char* name : {"containers", "trees"}) {
    auto e = make_feature_extractor(name, test_options());
    expect_finite(e->extract(flat));
    expect_finite(e->extract(scaled(test_mesh(1, 2, 1), 1e-4f)));
    EXPECT_THROW(e->extract(Mesh{}), ValidationError) << name;
    EXPECT_THROW(e->distance({1.0f}, {1.0f}), Error);
  }
}

TEST(FeatureExtractor, TextonDictionaryIsCachedAndChecked) {
  REQUIRE_RENDERER();
  FeatureOptions o = test_options();
  o.texton_dictionary = temp_path("cache.json");
  std::filesystem::remove(o.texton_dictionary);
  const auto f1 = make_feature_extractor("trees", o)->extract(test_mesh(1, 2, 1));
  ASSERT_TRUE(std::filesystem::exists(o.texton_dictionary));
  const auto f2 = make_feature_extractor("trees", o)->extract(test_mesh(1, 2, 1));
  EXPECT_EQ(f1, f2);
  FeatureOptions other = o;
  other.textons.seed = 99;  // same file, different options: refused rather than silently reused
  EXPECT_THROW(make_feature_extractor("trees", other), FormatError);
}

// Options read from a bundle never write: a named dictionary that is missing is an IoError, and neither it
// nor its folders appear (issue 16: `encode` used to create the path).
TEST(FeatureExtractor, OptionsThatMayNotWriteNeverCreateTheDictionary) {
  REQUIRE_RENDERER();
  FeatureOptions o = test_options();
  const std::filesystem::path folder = std::filesystem::path(temp_path("no_such_folder"));
  std::filesystem::remove_all(folder);
  o.texton_dictionary = (folder / "deeper" / "textons.json").string();
  o.write_texton_dictionary = false;
  try {
    make_feature_extractor("trees", o);
    ADD_FAILURE() << "a missing texton dictionary was accepted";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find(o.texton_dictionary), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(folder));
}

TEST(FeatureExtractor, BatchMatchesSingleShapesWithTwoThreads) {
  REQUIRE_RENDERER();
  const ProceduralModel& m = model("containers");
  std::vector<Params> raw;
  for (uint64_t s = 0; s < 6; ++s) raw.push_back(m.random(s));
  const FeatureOptions o = test_options();
  size_t calls = 0, last = 0;
  const auto rows = extract_features(m, raw, o, 2, [&](size_t done, size_t total) {
    ++calls;
    last = done;
    EXPECT_EQ(total, raw.size());
  });
  EXPECT_EQ(calls, raw.size());
  EXPECT_EQ(last, raw.size());
  auto e = make_feature_extractor("containers", o);
  ASSERT_EQ(rows.size(), raw.size());
  for (size_t i = 0; i < raw.size(); ++i) EXPECT_EQ(rows[i], e->extract(m.generate(raw[i]))) << "shape " << i;

  raw[4][0] = std::nan("");
  try {
    extract_features(m, raw, o, 2);
    FAIL() << "a NaN parameter must fail";
  } catch (const FeatureBatchError& error) {
    EXPECT_EQ(error.index, 4u);
  }
}

// denormalize() can round past a bound (max * 1.0000000000000002): clamp to the spec's range.
Params step_params(const ParamSpec& spec, const std::vector<double>& unit) {
  Params raw = spec.denormalize(unit);
  for (size_t i = 0; i < raw.size(); ++i) raw[i] = std::clamp(raw[i], spec[i].min, spec[i].max);
  return raw;
}

// Yumer et al. need f continuous in p: a small step moves f less than an independent random shape does.
// The issue asks for 200 trials: bench/features_bench.cpp (BM_NeighbourTest) runs those; here 20 per model.
double neighbour_pass_rate(const std::string& name, int trials, double step) {
  const ProceduralModel& m = model(name);
  auto e = make_feature_extractor(name, test_options());
  std::mt19937_64 rng(12345);
  std::uniform_int_distribution<int> sign(0, 1);
  int passed = 0;
  for (int t = 0; t < trials; ++t) {
    const Params p = m.random(1000 + 2 * t), q = m.random(1001 + 2 * t);
    std::vector<double> unit = m.spec().normalize(p);
    for (double& u : unit) u = std::clamp(u + (sign(rng) ? step : -step), 0.0, 1.0);
    const auto fp = e->extract(m.generate(p));
    const auto fn = e->extract(m.generate(step_params(m.spec(), unit)));
    const auto fq = e->extract(m.generate(q));
    if (e->distance(fp, fn) < e->distance(fp, fq)) ++passed;
  }
  return double(passed) / trials;
}

TEST(FeatureExtractor, NeighbourTestContainers) {
  REQUIRE_RENDERER();
  EXPECT_GE(neighbour_pass_rate("containers", 20, 0.01), 0.95);
}

TEST(FeatureExtractor, NeighbourTestTrees) {
  REQUIRE_RENDERER();
  EXPECT_GE(neighbour_pass_rate("trees", 20, 0.01), 0.95);
}

}  // namespace
}  // namespace procspace
