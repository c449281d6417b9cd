#include "procspace/models/barycentric.hpp"

#include <gtest/gtest.h>

#include "common/test_vectors.hpp"

#include <numeric>
#include <random>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

constexpr double kTol = 1e-9;
const BarycentricKind kKinds[] = {BarycentricKind::kWachspress, BarycentricKind::kMeanValue};

double sum(const std::vector<double>& w) {
  return std::accumulate(w.begin(), w.end(), 0.0);
}

Eigen::Vector2d reproduce(const Polygon& p, const std::vector<double>& w) {
  Eigen::Vector2d x = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < p.size(); ++i) x += w[i] * p[i];
  return x;
}

TEST(RegularPolygon, VerticesOnUnitCircleCounterClockwiseFromTop) {
  const Polygon p = regular_polygon(5);
  ASSERT_EQ(p.size(), 5u);
  EXPECT_NEAR(p[0].x(), 0.0, kTol);
  EXPECT_NEAR(p[0].y(), 1.0, kTol);
  for (const auto& v : p) EXPECT_NEAR(v.norm(), 1.0, kTol);
  EXPECT_LT(p[1].x(), 0.0);  // counter-clockwise: the second vertex is to the left of the top one
  EXPECT_THROW(regular_polygon(0), Error);
}

TEST(Barycentric, SumToOneNonNegativeAndLinearPrecisionInside) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 3; n <= 8; ++n) {
    const Polygon p = regular_polygon(n);
    for (int trial = 0; trial < 200; ++trial) {
      const Eigen::Vector2d x(u(rng), u(rng));
      if (!contains(p, x)) continue;
      for (BarycentricKind kind : kKinds) {
        const auto w = barycentric_coordinates(kind, p, x);
        ASSERT_EQ(w.size(), size_t(n));
        EXPECT_NEAR(sum(w), 1.0, kTol);
        for (double wi : w) EXPECT_GE(wi, -kTol);
        // Both coordinates reproduce linear functions: sum w_i v_i = x.
        EXPECT_LT((reproduce(p, w) - x).norm(), 1e-9) << "n=" << n;
      }
    }
  }
}

TEST(Barycentric, ReproduceCornersAndNearCorners) {
  for (int n = 3; n <= 7; ++n) {
    const Polygon p = regular_polygon(n);
    for (BarycentricKind kind : kKinds) {
      for (int i = 0; i < n; ++i) {
        const auto w = barycentric_coordinates(kind, p, p[size_t(i)]);
        for (int j = 0; j < n; ++j) EXPECT_NEAR(w[size_t(j)], i == j ? 1.0 : 0.0, kTol);
        // Just inside the corner the weight of that corner tends to 1 (continuity at the vertex).
        const Eigen::Vector2d near = p[size_t(i)] * (1.0 - 1e-7);
        EXPECT_NEAR(barycentric_coordinates(kind, p, near)[size_t(i)], 1.0, 1e-5);
      }
    }
  }
}

TEST(Barycentric, ContinuousAcrossTheInteriorAndOntoEdges) {
  const Polygon p = regular_polygon(6);
  const Eigen::Vector2d mid = 0.5 * (p[1] + p[2]);
  for (BarycentricKind kind : kKinds) {
    const auto on_edge = barycentric_coordinates(kind, p, mid);
    EXPECT_NEAR(on_edge[1], 0.5, kTol);
    EXPECT_NEAR(on_edge[2], 0.5, kTol);
    const auto inside = barycentric_coordinates(kind, p, mid * (1.0 - 1e-8));
    for (size_t i = 0; i < p.size(); ++i) EXPECT_NEAR(inside[i], on_edge[i], 1e-5);
    // A small move changes the weights a little (Lipschitz-like along a path through the centre).
    Eigen::Vector2d x(-0.5, -0.3);
    auto prev = barycentric_coordinates(kind, p, x);
    for (int k = 0; k < 100; ++k) {
      x += Eigen::Vector2d(0.01, 0.006);
      const auto w = barycentric_coordinates(kind, p, x);
      for (size_t i = 0; i < p.size(); ++i) EXPECT_LT(std::abs(w[i] - prev[i]), 0.05);
      prev = w;
    }
  }
}

TEST(Barycentric, CentreOfRegularPolygonWeighsAllEqually) {
  for (int n = 3; n <= 8; ++n)
    for (BarycentricKind kind : kKinds)
      for (double w : barycentric_coordinates(kind, regular_polygon(n), Eigen::Vector2d::Zero()))
        EXPECT_NEAR(w, 1.0 / n, kTol);
}

TEST(Barycentric, OutsidePointsAreClampedToTheBoundary) {
  const Polygon p = regular_polygon(4);  // vertices (0,1), (-1,0), (0,-1), (1,0)
  const Eigen::Vector2d far(5.0, 0.0);
  EXPECT_FALSE(contains(p, far));
  EXPECT_LT((clamp_to_polygon(p, far) - p[3]).norm(), kTol);
  for (BarycentricKind kind : kKinds) {
    const auto w = barycentric_coordinates(kind, p, far);
    EXPECT_NEAR(w[3], 1.0, kTol);
    const auto edge = barycentric_coordinates(kind, p, Eigen::Vector2d(2.0, 2.0));  // nearest: mid of v3-v0
    EXPECT_NEAR(edge[0], 0.5, kTol);
    EXPECT_NEAR(edge[3], 0.5, kTol);
    for (double wi : edge) EXPECT_GE(wi, -kTol);
  }
}

TEST(Barycentric, OneAndTwoModels) {
  for (BarycentricKind kind : kKinds) {
    EXPECT_EQ(barycentric_coordinates(kind, regular_polygon(1), Eigen::Vector2d(0.3, 0.2)),
              std::vector<double>({1.0}));
    const auto w = barycentric_coordinates(kind, regular_polygon(2), Eigen::Vector2d(0.5, 0.7));
    EXPECT_NEAR(w[0], 0.25, kTol);
    EXPECT_NEAR(w[1], 0.75, kTol);
    EXPECT_THROW(barycentric_coordinates(kind, Polygon{}, Eigen::Vector2d::Zero()), Error);
  }
}

TEST(Blend, WeightedSumOfLatentPoints) {
  const std::vector<Eigen::VectorXf> z = {vec3(1, 0, 0), vec3(0, 2, 0)};
  const Eigen::VectorXf b = blend({0.25, 0.75}, z);
  EXPECT_NEAR(b[0], 0.25f, 1e-6f);
  EXPECT_NEAR(b[1], 1.5f, 1e-6f);
  EXPECT_NEAR(b[2], 0.0f, 1e-6f);
  EXPECT_THROW(blend({1.0}, z), Error);
}

}  // namespace
}  // namespace procspace
