// Trees rule set: spec, presets, determinism, continuity (Talton 2008 6.1) and bounded output.
#include <gtest/gtest.h>

#include <cstdio>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace {
namespace {

const ProceduralModel& trees() {
  return model("trees");
}

float extent(const Mesh& m) {
  const auto [lo, hi] = m.bounds();
  return (hi - lo).norm();
}

// Nearest-vertex queries on a dense uniform grid (counting sort of the points into cells).
class NearestVertex {
 public:
  NearestVertex(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3f& lo,
                const Eigen::Vector3f& hi)
      : points_(points),
        res_(std::clamp(static_cast<int>(std::cbrt(static_cast<double>(points.size()))), 8, 128)),
        lo_(lo),
        cell_(std::max((hi - lo).maxCoeff(), 1e-6f) / static_cast<float>(res_)) {
    start_.assign(static_cast<size_t>(res_) * res_ * res_ + 1, 0);
    std::vector<int> cell_of(points.size());
    for (size_t i = 0; i < points.size(); ++i) ++start_[(cell_of[i] = index(cell(points[i]))) + 1];
    for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
    order_.resize(points.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < points.size(); ++i) order_[fill[cell_of[i]]++] = static_cast<int>(i);
  }
  float distance(const Eigen::Vector3f& q) const {
    const std::array<int, 3> c = cell(q);
    float best = INFINITY;
    for (int r = 0; r < res_; ++r) {  // shells of cells at Chebyshev radius r
      for (int x = std::max(c[0] - r, 0); x <= std::min(c[0] + r, res_ - 1); ++x) {
        for (int y = std::max(c[1] - r, 0); y <= std::min(c[1] + r, res_ - 1); ++y) {
          const bool face = std::abs(x - c[0]) == r || std::abs(y - c[1]) == r;
          for (int z = c[2] - r; z <= c[2] + r; z += face ? 1 : std::max(2 * r, 1)) {
            if (z < 0 || z >= res_) continue;
            const int k = index({x, y, z});
            for (int i = start_[k]; i < start_[k + 1]; ++i)
              best = std::min(best, (points_[order_[i]] - q).norm());
          }
        }
      }
      if (best <= static_cast<float>(r) * cell_) break;
    }
    return best;
  }

 private:
  std::array<int, 3> cell(const Eigen::Vector3f& q) const {
    const Eigen::Vector3f u = (q - lo_) / cell_;
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>(std::floor(u[a])), 0, res_ - 1);
    return c;
  }
  int index(const std::array<int, 3>& c) const { return (c[0] * res_ + c[1]) * res_ + c[2]; }
  const std::vector<Eigen::Vector3f>& points_;
  int res_;
  Eigen::Vector3f lo_;
  float cell_;
  std::vector<int> start_, order_;
};

// Area-weighted symmetric chamfer distance between the surfaces: triangle centroids weighted by area, each
// matched to the nearest centroid of the other mesh. Parts that appear or vanish at zero size weigh
// nothing, so it stays meaningful when the topology changes; a moved part weighs by its area.
struct Samples {
  std::vector<Eigen::Vector3f> points;
  std::vector<double> weights;
  double total = 0;
};
Samples samples(const Mesh& m) {
  Samples s;
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3f &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
    s.points.push_back((a + b + c) / 3.0f);
    s.weights.push_back(0.5 * static_cast<double>((b - a).cross(c - a).norm()));
    s.total += s.weights.back();
  }
  return s;
}
float chamfer(const Mesh& a, const Mesh& b) {
  const Samples sa = samples(a), sb = samples(b);
  const auto [la, ha] = a.bounds();
  const auto [lb, hb] = b.bounds();
  const Eigen::Vector3f lo = la.cwiseMin(lb), hi = ha.cwiseMax(hb);
  const NearestVertex na(sa.points, lo, hi), nb(sb.points, lo, hi);
  // A sample that did not move has distance 0 (shortcut for the common case of a local change).
  const size_t common = std::min(sa.points.size(), sb.points.size());
  double ab = 0, ba = 0;
  for (size_t i = 0; i < sa.points.size(); ++i)
    if (!(i < common && sa.points[i] == sb.points[i])) ab += sa.weights[i] * nb.distance(sa.points[i]);
  for (size_t i = 0; i < sb.points.size(); ++i)
    if (!(i < common && sa.points[i] == sb.points[i])) ba += sb.weights[i] * na.distance(sb.points[i]);
  return static_cast<float>(0.5 * (ab / std::max(sa.total, 1e-12) + ba / std::max(sb.total, 1e-12)));
}

// Area-weighted mean displacement of triangle centroids matched by index (same topology only): an upper
// bound of chamfer() that needs no search.
float matched_displacement(const Mesh& a, const Mesh& b) {
  const Samples sa = samples(a), sb = samples(b);
  double sum = 0;
  for (size_t i = 0; i < sa.points.size(); ++i)
    sum += 0.5 * (sa.weights[i] + sb.weights[i]) * (sa.points[i] - sb.points[i]).norm();
  return static_cast<float>(sum / std::max(0.5 * (sa.total + sb.total), 1e-12));
}

size_t count_part(const Mesh& m, Part part) {
  return static_cast<size_t>(std::count(m.parts.begin(), m.parts.end(), part));
}

TEST(Trees, SpecHasAboutOneHundredValidParameters) {
  const ParamSpec& spec = trees().spec();
  EXPECT_GE(spec.size(), 90u);
  EXPECT_LE(spec.size(), 110u);
  std::set<std::string> names;
  for (const Param& p : spec.params()) {
    EXPECT_TRUE(names.insert(p.name).second) << p.name;
    EXPECT_NE(p.name.find('.'), std::string::npos) << p.name;
    EXPECT_LT(p.min, p.max) << p.name;
    EXPECT_GE(p.default_value, p.min) << p.name;
    EXPECT_LE(p.default_value, p.max) << p.name;
    EXPECT_FALSE(p.description.empty()) << p.name;
  }
  for (const char* required :
       {"tree.shape", "tree.levels", "tree.base_size", "trunk.base_splits", "leaves.count", "prune.ratio",
        "level0.length", "level1.down_angle", "level3.rotate_v"})
    EXPECT_TRUE(spec.find(required)) << required;
}

TEST(Trees, SpeciesPresetsGenerateValidUprightTrees) {
  EXPECT_EQ(trees().presets().size(), 12u);
  for (const char* name :
       {"quaking_aspen", "black_tupelo", "weeping_willow", "california_black_oak", "palm", "douglas_fir",
        "japanese_maple", "small_pine", "white_birch", "callistemon", "small_maple", "willow"}) {
    SCOPED_TRACE(name);
    const Params p = trees().preset(name);
    EXPECT_NO_THROW(trees().spec().validate(p));
    const Mesh mesh = trees().generate(p);
    EXPECT_NO_THROW(mesh.validate());
    EXPECT_GT(count_part(mesh, Part::kBark), 100u);
    EXPECT_GT(count_part(mesh, Part::kLeaf), 100u);
    EXPECT_EQ(count_part(mesh, Part::kBark) + count_part(mesh, Part::kLeaf), mesh.triangle_count());
    // Trunk base at the origin, tree grows along +Y.
    EXPECT_NEAR(mesh.positions[0].y(), 0.0f, 1e-5f);
    const auto [lo, hi] = mesh.bounds();
    EXPECT_GT(hi.y(), 3.0f);
    EXPECT_GT(hi.y(), -lo.y() * 3.0f);
    EXPECT_LE(mesh.triangle_count(), 50000u);  // stem and leaf budgets: at most 49.3k (douglas_fir)
  }
}

// Blender sapling's keys mapped onto ours (trees_params.cpp, from_sapling), on douglas_fir.py.
TEST(Trees, SaplingPresetsMapTheirKeys) {
  const ParamSpec& spec = trees().spec();
  const Params fir = trees().preset("douglas_fir");
  const auto at = [&](const char* name) { return fir[spec.index_of(name)]; };
  EXPECT_DOUBLE_EQ(at("tree.scale"), 25.0);    // 35, clamped to the range
  EXPECT_DOUBLE_EQ(at("tree.scale_v"), 10.0);  // 15, clamped
  // downAngle 130, downAngleV 30 (slope mode): W&P's (130 - 5/8 30, -5/8 30).
  EXPECT_NEAR(at("level1.down_angle"), 111.25, 1e-4);
  EXPECT_NEAR(at("level1.down_angle_slope"), -18.75, 1e-4);
  EXPECT_NEAR(at("level2.rotate_alternate"), 0.5, 1e-6);          // rotate -45: +-45, 90 degrees apart
  EXPECT_NEAR(at("level3.rotate_alternate"), 120.0 / 180, 1e-6);  // rotate -60
  EXPECT_NEAR(at("level0.curve_v"), 8.0, 1e-5);                   // curveV 40 / 5
  EXPECT_NEAR(at("tree.attraction_up"), 0.2, 1e-6);               // mean of levels 2, 3: 0.25, 0.15
  EXPECT_NEAR(at("tree.flare"), 0.3, 1e-6);                       // rootFlare 1.3
  EXPECT_NEAR(at("leaves.down_angle"), 40.0, 1e-5);               // 45 sloping by 10: 35 .. 45
  EXPECT_NEAR(at("leaves.down_angle_v"), 5.0, 1e-5);
  EXPECT_DOUBLE_EQ(at("prune.ratio"), 0.0);  // prune off in every sapling preset
  // W&P presets keep their shipped values (nRotate -120 alternates by 120 degrees, as before).
  const Params willow = trees().preset("weeping_willow");
  EXPECT_NEAR(willow[spec.index_of("level1.rotate_alternate")], 120.0 / 180, 1e-6);
}

// Draws from the design prior: reproducible, inside the ranges, and the uniform draws as before the prior
// (std::mt19937_64, one (x >> 11) 2^-53 per parameter, denormalized).
TEST(Trees, PriorDrawsAreDeterministicAndInRange) {
  const ParamSpec& spec = trees().spec();
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    const Params p = trees().random(seed, Prior::kDesign);
    ASSERT_EQ(p, trees().random(seed, Prior::kDesign)) << seed;
    ASSERT_NO_THROW(spec.validate(p)) << seed;
    std::mt19937_64 rng(seed);
    std::vector<double> unit(spec.size());
    for (double& u : unit) u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    ASSERT_EQ(trees().random(seed, Prior::kUniform), spec.denormalize(unit)) << seed;
  }
}

// Leaf area (one side) over the crown's bounding width x height: 0.01 .. 2 for the species but callistemon
// (7.5, a bush of long leaves); above kLeafBlob the leaves hide trunk and branches (a leaf blob).
double leaf_coverage(const Mesh& m) {
  double leaf = 0;
  for (size_t i = 0; i < m.triangle_count(); ++i) {
    if (m.parts[i] != Part::kLeaf) continue;
    const Eigen::Vector3i& t = m.triangles[i];
    const Eigen::Vector3f& a = m.positions[t[0]];
    leaf += 0.25 * (m.positions[t[1]] - a).cross(m.positions[t[2]] - a).norm();  // half: leaves are two-sided
  }
  const auto [lo, hi] = m.bounds();
  const double width = std::max(hi.x() - lo.x(), hi.z() - lo.z()), height = hi.y() - lo.y();
  return leaf / std::max(width * height, 1e-9);
}
constexpr double kLeafBlob = 4.0;

// Trees with its own mixture weight, to look at the free draws alone.
class TreesWithPresetWeight : public ProceduralModel {
 public:
  explicit TreesWithPresetWeight(double weight) : prior_(trees().design_prior()) {
    prior_.preset_weight = weight;
  }
  std::string name() const override { return trees().name(); }
  std::string description() const override { return trees().description(); }
  const ParamSpec& spec() const override { return trees().spec(); }
  const std::vector<Preset>& presets() const override { return trees().presets(); }
  Mesh generate(const Params& raw) const override { return trees().generate(raw); }
  const DesignPrior& design_prior() const override { return prior_; }

 private:
  DesignPrior prior_;
};

struct LeafStats {
  int blobs = 0;  // coverage above kLeafBlob
  double median = 0;
};
LeafStats leaf_stats(const ProceduralModel& m, Prior prior) {
  std::vector<double> coverage;
  for (uint64_t seed = 0; seed < 200; ++seed)
    coverage.push_back(leaf_coverage(m.generate(m.random(seed, prior))));
  LeafStats s;
  for (double c : coverage) s.blobs += c > kLeafBlob;
  std::nth_element(coverage.begin(), coverage.begin() + 100, coverage.end());
  s.median = coverage[100];
  return s;
}

// Issue 12: uniform trees are mostly leaf blobs, design-prior trees show their branches. Measured over seeds
// 0..199: uniform 95 blobs, median coverage 3.5; design prior 9 blobs (callistemon and blends of small trees
// with large leaves), median 0.42; its free draws alone 2 blobs, median 0.34.
TEST(Trees, DesignPriorDrawsFewLeafBlobs) {
  const LeafStats uniform = leaf_stats(trees(), Prior::kUniform);
  const LeafStats design = leaf_stats(trees(), Prior::kDesign);
  const LeafStats free = leaf_stats(TreesWithPresetWeight(0.0), Prior::kDesign);
  std::printf("leaf blobs of 200: uniform %d (median %.2f), design %d (%.2f), free draws %d (%.2f)\n",
              uniform.blobs, uniform.median, design.blobs, design.median, free.blobs, free.median);
  EXPECT_GT(uniform.blobs, 60);  // the bounds below fail on the uniform prior
  EXPECT_GT(uniform.median, 2.0);
  EXPECT_LE(design.blobs, 20);
  EXPECT_LE(free.blobs, 6);
  for (double median : {design.median, free.median}) {
    EXPECT_GT(median, 0.1);  // leaves still show
    EXPECT_LT(median, 1.0);
  }
}

TEST(Trees, LeavesAreDoubleSided) {
  const Mesh mesh = trees().generate(trees().spec().defaults());
  // Each leaf is two quads with opposite normals over the same four corners.
  size_t first = 0;
  while (first < mesh.parts.size() && mesh.parts[first] != Part::kLeaf) ++first;
  ASSERT_LT(first + 3, mesh.parts.size());
  const Eigen::Vector3f n_front = mesh.normals[mesh.triangles[first][0]];
  const Eigen::Vector3f n_back = mesh.normals[mesh.triangles[first + 2][0]];
  EXPECT_NEAR(n_front.dot(n_back), -1.0f, 1e-4f);
}

TEST(Trees, GenerationIsDeterministic) {
  const Params p = trees().random(7);
  const Mesh a = trees().generate(p);
  const Mesh b = trees().generate(p);
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  ASSERT_EQ(a.triangle_count(), b.triangle_count());
  for (size_t i = 0; i < a.vertex_count(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << i;
  for (size_t i = 0; i < a.triangle_count(); ++i) ASSERT_EQ(a.triangles[i], b.triangles[i]) << i;
}

TEST(Trees, RejectsInvalidParameters) {
  Params p = trees().spec().defaults();
  p[trees().spec().index_of("tree.levels")] = 9.0;
  EXPECT_THROW(trees().generate(p), ParamError);
  p.pop_back();
  EXPECT_THROW(trees().generate(p), ParamError);
}

TEST(Trees, FractionalLevelsGrowTheNextLevelIn) {
  const size_t levels = trees().spec().index_of("tree.levels");
  Params p = trees().preset("quaking_aspen");
  p[levels] = 2.0;
  const Mesh two = trees().generate(p);
  p[levels] = 2.001;
  const Mesh just_above = trees().generate(p);
  p[levels] = 2.5;
  const Mesh half = trees().generate(p);
  const float size = extent(two);
  // Level 2 appears at 0.1% of its length: the shape barely moves, although its topology grows.
  EXPECT_GT(just_above.vertex_count(), two.vertex_count());
  EXPECT_LT(chamfer(two, just_above), 1e-4f * size);
  EXPECT_GT(chamfer(two, half), 20.0f * chamfer(two, just_above));
}

TEST(Trees, CountsActContinuously) {
  // A 5th branch of level 1 grows in as level1.branches goes 4 -> 5, sliding in from the trunk's tip.
  Params p = trees().preset("quaking_aspen");
  p[trees().spec().index_of("tree.levels")] = 2.0;
  const size_t branches = trees().spec().index_of("level1.branches");
  const auto at = [&](double count) {
    p[branches] = count;
    return trees().generate(p);
  };
  const Mesh four = at(4.0), grown_in = at(4.001), half = at(4.5), five = at(5.0);
  EXPECT_GT(grown_in.vertex_count(), four.vertex_count());
  EXPECT_GT(five.vertex_count(), four.vertex_count());
  const float size = extent(four);
  EXPECT_LT(chamfer(four, grown_in), 1e-4f * size);
  EXPECT_GT(chamfer(four, half), 10.0f * chamfer(four, grown_in));
}

// Every parameter, moved by 1e-3 of its range at kPointsPerParameter of kContinuityVectors random vectors
// (parameter i at vectors i, i + 1, ... mod kContinuityVectors, so each vector carries a share of the
// parameters), must move the surface (relative to the tree's extent) by a bounded amount that shrinks with
// the step: a jump inside the step would keep the distance at 1e-4 of the range about as large as at 1e-3
// (check 2), or make the 1e-3 distance far exceed 10x the 1e-4 one (check 3). The bound 0.05 is ~8x the
// largest value measured (level1.rotate, whose k-th child turns by k times the change); tolerances
// 1e-5 / 1e-3 absorb float noise and clamp thresholds. Distances are matched_displacement() when the
// triangle counts agree; where that fails the checks (e.g. one leaf vanished and another appeared, so
// indices no longer correspond), chamfer() decides.
constexpr uint64_t kContinuityVectors = 8;
constexpr uint64_t kPointsPerParameter = 3;

TEST(Trees, EveryParameterIsContinuous) {
  const ParamSpec& spec = trees().spec();
  const auto passes = [](float big, float small) {
    return big < 0.05f && small <= 0.5f * big + 1e-5f && big <= 30.0f * small + 1e-3f;
  };
  std::vector<Params> points;
  std::vector<Mesh> bases;
  for (uint64_t v = 0; v < kContinuityVectors; ++v) {
    points.push_back(trees().random(1000 + v));
    bases.push_back(trees().generate(points.back()));
  }
  for (size_t i = 0; i < spec.size(); ++i) {
    for (uint64_t j = 0; j < kPointsPerParameter; ++j) {
      const uint64_t v = (i + j) % kContinuityVectors;
      const Params& p = points[v];
      const Mesh& base = bases[v];
      const float size = extent(base);
      const double range = spec[i].max - spec[i].min;
      const double dir = p[i] + 1e-3 * range <= spec[i].max ? 1.0 : -1.0;
      Params big = p, small = p;
      big[i] += dir * 1e-3 * range;
      small[i] += dir * 1e-4 * range;
      const Mesh m_big = trees().generate(big), m_small = trees().generate(small);
      const auto distance = [&](const Mesh& m) {
        return (m.triangle_count() == base.triangle_count() ? matched_displacement(base, m)
                                                            : chamfer(base, m)) /
               size;
      };
      float d_big = distance(m_big), d_small = distance(m_small);
      if (!passes(d_big, d_small)) {
        d_big = chamfer(base, m_big) / size;
        d_small = chamfer(base, m_small) / size;
      }
      EXPECT_LT(d_big, 0.05f) << "vector " << v << " " << spec[i].name;
      EXPECT_LE(d_small, 0.5f * d_big + 1e-5f) << "vector " << v << " " << spec[i].name;
      EXPECT_LE(d_big, 30.0f * d_small + 1e-3f) << "vector " << v << " " << spec[i].name;
    }
  }
}

TEST(Trees, RandomParametersGiveBoundedValidMeshes) {
  for (uint64_t seed = 0; seed < 200; ++seed) {
    SCOPED_TRACE(seed);
    const Params p = trees().random(seed);
    const Mesh mesh = trees().generate(p);
    ASSERT_NO_THROW(mesh.validate());
    ASSERT_FALSE(mesh.empty());
    const auto [lo, hi] = mesh.bounds();
    // Trunk <= (25 + 10 m) * 1.5 * z_scale 2; crowns within about a trunk length (measured max 65 m over 2000
    // seeds).
    EXPECT_LT(hi.cwiseAbs().maxCoeff(), 100.0f);
    EXPECT_LT(lo.cwiseAbs().maxCoeff(), 100.0f);
    EXPECT_GT(hi.y(), 0.0f);
    EXPECT_LT(mesh.triangle_count(), 100000u);
  }
}

}  // namespace
}  // namespace procspace
