// Properties every registered procedural model must have, whatever its rule set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "common/mesh_metrics.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace {
namespace {

// Sanity bounds on a generated shape, in metres (docs/FORMATS.md): no container or tree reaches 150 m
// (random trees measure up to ~80 m) or shrinks below a centimetre, and none needs more than 100k triangles
// (random trees: ~65k), so these catch runaway recursion, overflow and collapse, not style.
constexpr float kMaxCoordinate = 150.0f;
constexpr double kMinDiagonal = 0.01, kMaxDiagonal = 150.0;
constexpr size_t kMaxTriangles = 100'000;
constexpr int kRandomShapes = 200;

// Continuity: moving one parameter by kStep of its range moves the vertex set by at most kContinuityBound
// bounding diagonals in symmetric chamfer distance (test::chamfer_distance), i.e. a Lipschitz constant of
// kContinuityBound / kStep = 20 diagonals per full range; measured worst cases are 0.0003 (containers) and
// 0.0064 (trees). The mean dilutes a small part popping in or out, so the Hausdorff distance over the same
// queries is bounded too, by kHausdorffBound (50 diagonals per range): a jump of a visible part fails both.
constexpr double kStep = 1e-3;
constexpr double kContinuityBound = 0.02;
constexpr double kHausdorffBound = 0.05;
constexpr int kContinuityPoints = 2;
constexpr size_t kChamferQueries = 4000;  // per direction; see test::chamfer_distance

class EveryModel : public ::testing::TestWithParam<std::string> {
 protected:
  const ProceduralModel& m() const { return model(GetParam()); }
};

TEST(Models, RegistryHasContainersAndTrees) {
  const std::vector<std::string> names = model_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "containers"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "trees"), names.end());
  try {
    model("teapots");
    ADD_FAILURE() << "found a model called teapots";
  } catch (const ParamError& e) {
    EXPECT_NE(std::string(e.what()).find("containers"), std::string::npos) << e.what();
  }
}

TEST_P(EveryModel, SpecSizeMatchesThePaper) {
  // Yumer et al. 2015: containers have 72 parameters, trees about 100.
  const size_t n = m().spec().size();
  if (GetParam() == "containers") {
    EXPECT_EQ(n, 72u);
  }
  if (GetParam() == "trees") {
    EXPECT_GE(n, 90u);
    EXPECT_LE(n, 110u);
  }
  EXPECT_EQ(m().name(), GetParam());
  EXPECT_FALSE(m().description().empty());
  for (const Param& p : m().spec().params()) EXPECT_FALSE(p.description.empty()) << p.name;
}

TEST_P(EveryModel, GenerateIsDeterministic) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const Params raw = m().random(seed);
    EXPECT_EQ(raw, m().random(seed));
    const Mesh a = m().generate(raw), b = m().generate(raw);
    EXPECT_EQ(a.positions, b.positions) << "seed " << seed;
    EXPECT_EQ(a.normals, b.normals) << "seed " << seed;
    EXPECT_EQ(a.triangles, b.triangles) << "seed " << seed;
    EXPECT_EQ(a.parts, b.parts) << "seed " << seed;
  }
}

TEST_P(EveryModel, PresetsAndDefaultsGenerateValidMeshes) {
  EXPECT_FALSE(m().presets().empty());
  std::vector<Params> inputs{m().spec().defaults()};
  for (const Preset& p : m().presets()) inputs.push_back(m().preset(p.name));
  for (const Params& raw : inputs) {
    const Mesh mesh = m().generate(raw);
    EXPECT_NO_THROW(mesh.validate());
    EXPECT_FALSE(mesh.empty());
  }
  EXPECT_THROW(m().preset("no such preset"), ParamError);
}

TEST_P(EveryModel, GenerateRejectsInvalidParams) {
  Params raw = m().spec().defaults();
  raw[0] = m().spec()[0].max + 1.0;
  EXPECT_THROW(m().generate(raw), ParamError);
  raw[0] = std::nan("");
  EXPECT_THROW(m().generate(raw), ParamError);
  EXPECT_THROW(m().generate(Params(m().spec().size() + 1, 0.0)), ParamError);
}

TEST_P(EveryModel, RandomParamsGiveValidBoundedMeshes) {
  size_t distinct_sizes = 0;
  std::vector<std::pair<size_t, double>> seen;
  for (int seed = 0; seed < kRandomShapes; ++seed) {
    const Mesh mesh = m().generate(m().random(static_cast<uint64_t>(seed)));
    ASSERT_NO_THROW(mesh.validate()) << "seed " << seed;
    ASSERT_FALSE(mesh.empty()) << "seed " << seed;
    EXPECT_LE(mesh.triangle_count(), kMaxTriangles) << "seed " << seed;
    const auto [lo, hi] = mesh.bounds();
    EXPECT_LE(std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff()), kMaxCoordinate)
        << "seed " << seed;
    const double diagonal = test::bounding_diagonal(mesh);
    EXPECT_GE(diagonal, kMinDiagonal) << "seed " << seed;
    EXPECT_LE(diagonal, kMaxDiagonal) << "seed " << seed;
    const std::pair<size_t, double> signature{mesh.vertex_count(), diagonal};
    if (std::find(seen.begin(), seen.end(), signature) == seen.end()) {
      seen.push_back(signature);
      ++distinct_sizes;
    }
  }
  EXPECT_GT(distinct_sizes, 1u) << "every random parameter vector gave the same shape";
}

TEST_P(EveryModel, SmallParameterStepsMoveTheMeshALittle) {
  const ParamSpec& spec = m().spec();
  double worst_chamfer = 0.0, worst_hausdorff = 0.0;
  std::string worst_chamfer_name, worst_hausdorff_name;
  for (int point = 0; point < kContinuityPoints; ++point) {
    const Params raw = m().random(1000 + static_cast<uint64_t>(point));
    const Mesh base = m().generate(raw);
    const double diagonal = test::bounding_diagonal(base);
    ASSERT_GT(diagonal, 0.0);
    const std::vector<double> unit = spec.normalize(raw);
    for (size_t i = 0; i < spec.size(); ++i) {
      std::vector<double> moved = unit;
      moved[i] += moved[i] + kStep <= 1.0 ? kStep : -kStep;
      const Mesh shifted = m().generate(spec.denormalize(moved));
      const test::PointSetDistance d =
          test::point_set_distance(base.positions, shifted.positions, kChamferQueries);
      EXPECT_LE(d.chamfer / diagonal, kContinuityBound) << spec[i].name << " at point " << point;
      EXPECT_LE(d.hausdorff / diagonal, kHausdorffBound) << spec[i].name << " at point " << point;
      if (d.chamfer / diagonal > worst_chamfer) {
        worst_chamfer = d.chamfer / diagonal;
        worst_chamfer_name = spec[i].name;
      }
      if (d.hausdorff / diagonal > worst_hausdorff) {
        worst_hausdorff = d.hausdorff / diagonal;
        worst_hausdorff_name = spec[i].name;
      }
    }
  }
  RecordProperty("worst_chamfer_over_diagonal",
                 std::to_string(worst_chamfer) + " (" + worst_chamfer_name + ")");
  RecordProperty("worst_hausdorff_over_diagonal",
                 std::to_string(worst_hausdorff) + " (" + worst_hausdorff_name + ")");
}

INSTANTIATE_TEST_SUITE_P(Registered, EveryModel, ::testing::ValuesIn(model_names()),
                         [](const auto& info) { return info.param; });

TEST(MeshMetrics, ChamferDistanceOfKnownSets) {
  const std::vector<Eigen::Vector3f> a{{0, 0, 0}, {1, 0, 0}}, b{{0, 0, 0}, {1, 0.5f, 0}};
  EXPECT_NEAR(test::chamfer_distance(a, a), 0.0, 1e-12);
  // a->b: (0 + 0.5) / 2; b->a: (0 + 0.5) / 2; mean 0.25.
  EXPECT_NEAR(test::chamfer_distance(a, b), 0.25, 1e-6);
  std::vector<Eigen::Vector3f> cloud, shifted;
  for (int i = 0; i < 2000; ++i) {
    const float t = static_cast<float>(i);
    cloud.emplace_back(std::sin(t), std::cos(1.3f * t), 0.01f * t);
    shifted.push_back(cloud.back() + Eigen::Vector3f(0, 0, 1e-4f));
  }
  EXPECT_NEAR(test::chamfer_distance(cloud, shifted), 1e-4, 2e-5);
  const std::vector<Eigen::Vector3f> far{{100, 0, 0}};
  EXPECT_NEAR(test::chamfer_distance(a, far), 0.5 * (99.5 + 99.0), 1e-3);
  const test::PointSetDistance d = test::point_set_distance(a, b);
  EXPECT_NEAR(d.chamfer, 0.25, 1e-6);
  EXPECT_NEAR(d.hausdorff, 0.5, 1e-6);
  EXPECT_TRUE(std::isinf(test::chamfer_distance(a, {})));
}

}  // namespace
}  // namespace procspace
