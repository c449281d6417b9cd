#include "procspace/models/geometry.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/mesh_metrics.hpp"

namespace procspace {
namespace {

std::vector<Ring> straight_rings(int count, float radius) {
  std::vector<Ring> rings;
  for (int i = 0; i < count; ++i)
    rings.push_back({Eigen::Vector3f(0, static_cast<float>(i), 0), Eigen::Vector3f::UnitZ(),
                     Eigen::Vector3f::UnitX(), radius, radius});
  return rings;
}

// Each triangle's normal points away from `center` (true for convex closed shapes facing outward).
void expect_faces_point_away(const Mesh& m, const Eigen::Vector3f& center) {
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const Eigen::Vector3f a = m.positions[m.triangles[t][0]], b = m.positions[m.triangles[t][1]],
                          c = m.positions[m.triangles[t][2]];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    EXPECT_GT(n.dot((a + b + c) / 3.0f - center), 0.0f) << "triangle " << t;
  }
}

TEST(Geometry, TubeIsClosedOutwardManifold) {
  Mesh m;
  add_tube(straight_rings(5, 0.5f), 12, Part::kRod, m);
  ASSERT_NO_THROW(m.validate());
  const test::EdgeReport edges = test::edge_report(m);
  EXPECT_TRUE(edges.closed_manifold()) << edges.boundary << " boundary, " << edges.non_manifold
                                       << " non-manifold, " << edges.degenerate << " degenerate";
  // A 12-gon prism of circumradius 0.5 and height 4: area 0.5 * 12 * r^2 sin(30 deg).
  const double expected = 0.5 * 12 * 0.25 * std::sin(M_PI / 6.0) * 4.0;
  EXPECT_NEAR(test::signed_volume(m), expected, 1e-4);
  expect_faces_point_away(m, Eigen::Vector3f(0, 2, 0));
  for (Part p : m.parts) EXPECT_EQ(p, Part::kRod);
}

TEST(Geometry, BentTwistedTubeIsClosedAndOutward) {
  std::vector<Ring> rings;
  std::vector<float> twist;
  for (int i = 0; i < 8; ++i) {
    const float a = 0.2f * static_cast<float>(i);
    const Eigen::Vector3f dir(std::sin(a), std::cos(a), 0.0f);
    const auto [u, v] = perpendicular_frame(dir);
    rings.push_back({Eigen::Vector3f(3.0f * (1 - std::cos(a)), 3.0f * std::sin(a), 0), u, v, 0.4f, 0.25f});
    twist.push_back(0.05f * static_cast<float>(i));
  }
  Mesh m;
  add_tube(rings, 9, Part::kBark, m, true, true, twist);
  ASSERT_NO_THROW(m.validate());
  EXPECT_TRUE(test::edge_report(m).closed_manifold());
  EXPECT_GT(test::signed_volume(m), 0.0);
}

TEST(Geometry, PerpendicularFrameIsOrthonormalAndRightHanded) {
  for (const Eigen::Vector3f& dir :
       {Eigen::Vector3f(0, 1, 0), Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(0.3f, -0.2f, 0.9f)}) {
    const Eigen::Vector3f d = dir.normalized();
    const auto [u, v] = perpendicular_frame(d);
    EXPECT_NEAR(u.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(v.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(u.dot(d), 0.0f, 1e-5f);
    EXPECT_NEAR(v.dot(d), 0.0f, 1e-5f);
    EXPECT_NEAR((u.cross(v) - d).norm(), 0.0f, 1e-5f);  // u x v along the path, as Ring asks
  }
}

TEST(Geometry, OpenTubeHasBoundaryLoops) {
  Mesh m;
  add_tube(straight_rings(3, 1.0f), 6, Part::kRod, m, false, false);
  const test::EdgeReport edges = test::edge_report(m);
  EXPECT_EQ(edges.boundary, 12u);  // two open 6-gons
  EXPECT_EQ(edges.non_manifold, 0u);
  EXPECT_EQ(m.triangle_count(), 2u * 2u * 6u);
}

TEST(Geometry, TubeTopologyDependsOnlyOnCounts) {
  Mesh a, b;
  add_tube(straight_rings(4, 0.5f), 7, Part::kRod, a);
  std::vector<Ring> wider = straight_rings(4, 0.9f);
  wider[2].center.x() = 0.3f;
  add_tube(wider, 7, Part::kRod, b);
  EXPECT_EQ(a.triangles, b.triangles);
}

TEST(Geometry, HexahedronIsClosedOutwardBox) {
  Mesh m;
  // Bottom and top CCW seen from +Y.
  add_hexahedron({Eigen::Vector3f(0, 0, 1), {1, 0, 1}, {1, 0, 0}, {0, 0, 0}},
                 {Eigen::Vector3f(0, 2, 1), {1, 2, 1}, {1, 2, 0}, {0, 2, 0}}, Part::kBody, m);
  ASSERT_NO_THROW(m.validate());
  EXPECT_TRUE(test::edge_report(m).closed_manifold());
  EXPECT_NEAR(test::signed_volume(m), 2.0, 1e-5);
  expect_faces_point_away(m, Eigen::Vector3f(0.5f, 1.0f, 0.5f));
  // Flat shading: each vertex normal agrees with its face.
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3f n =
        (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]).normalized();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((m.normals[t[k]] - n).norm(), 0.0f, 1e-5f);
  }
}

TEST(Geometry, QuadNormalFollowsWinding) {
  Mesh m;
  add_quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, Part::kPanel, m);
  ASSERT_EQ(m.triangle_count(), 2u);
  for (const Eigen::Vector3f& n : m.normals) EXPECT_NEAR((n - Eigen::Vector3f::UnitZ()).norm(), 0.0f, 1e-6f);
  EXPECT_EQ(test::edge_report(m).boundary, 4u);
}

TEST(Geometry, SampleMeshIsValidAndClosedExceptThePanel) {
  const Mesh m = test::sample_mesh();
  ASSERT_NO_THROW(m.validate());
  const test::EdgeReport edges = test::edge_report(m);
  EXPECT_EQ(edges.boundary, 4u);  // the open quad
  EXPECT_EQ(edges.non_manifold, 0u);
  EXPECT_GT(test::signed_volume(m), 0.0);
}

}  // namespace
}  // namespace procspace
