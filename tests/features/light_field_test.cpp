#include "procspace/features/light_field.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "procspace/models/error.hpp"
#include "procspace/models/geometry.hpp"

namespace procspace {
namespace {

constexpr float kEps = 1e-5f;

TEST(LightFieldTest, DodecahedronDirectionsAreUnitAndComeInAntipodalPairs) {
  const auto& d = dodecahedron_directions();
  for (size_t i = 0; i < d.size(); ++i) {
    EXPECT_NEAR(d[i].norm(), 1.0f, kEps) << i;
    int antipodes = 0, duplicates = 0;
    for (size_t j = 0; j < d.size(); ++j) {
      antipodes += (d[i] + d[j]).norm() < kEps;
      duplicates += j != i && (d[i] - d[j]).norm() < kEps;
    }
    EXPECT_EQ(antipodes, 1) << i;
    EXPECT_EQ(duplicates, 0) << i;
  }
}

TEST(LightFieldTest, DirectionsAreARegularDodecahedron) {
  // Each vertex has exactly 3 nearest neighbours, all at the edge angle acos(sqrt(5) / 3) (41.81 deg).
  const auto& d = dodecahedron_directions();
  const float edge_cos = std::sqrt(5.0f) / 3.0f;
  for (size_t i = 0; i < d.size(); ++i) {
    int neighbours = 0;
    for (size_t j = 0; j < d.size(); ++j) {
      if (j == i) continue;
      const float c = d[i].dot(d[j]);
      EXPECT_LE(c, edge_cos + kEps);
      neighbours += std::abs(c - edge_cos) < kEps;
    }
    EXPECT_EQ(neighbours, 3) << i;
  }
}

TEST(LightFieldTest, TenViewsAreOnePerAntipodalPairWithConsistentUp) {
  const auto& views = light_field_views();
  const auto& d = dodecahedron_directions();
  for (size_t i = 0; i < views.size(); ++i) {
    const View& v = views[i];
    EXPECT_TRUE(v.orthographic);
    bool in_dodecahedron = false;
    for (const Eigen::Vector3f& x : d) in_dodecahedron |= (x - v.direction).norm() < kEps;
    EXPECT_TRUE(in_dodecahedron) << i;
    EXPECT_NEAR(v.up.norm(), 1.0f, kEps);
    EXPECT_NEAR(v.up.dot(v.direction), 0.0f, kEps);
    EXPECT_GT(v.up.y(), 0.3f) << "up is world +Y projected on the image plane";
    for (size_t j = 0; j < i; ++j) {
      EXPECT_GT((v.direction + views[j].direction).norm(), 0.1f) << i << " and " << j << " are antipodal";
      EXPECT_GT((v.direction - views[j].direction).norm(), 0.1f) << i << " and " << j << " are the same";
    }
  }
}

class LightFieldRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      renderer_ = make_offscreen_renderer();
    } catch (const Error& e) {
      GTEST_SKIP() << "no offscreen GL context: " << e.what();
    }
  }
  std::unique_ptr<Renderer> renderer_;
};

// An L in the XY plane with a foot along +Z: no plane of symmetry.
Mesh l_shape() {
  Mesh m;
  const auto add_box = [&](const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
    add_hexahedron({Eigen::Vector3f(lo.x(), lo.y(), hi.z()),
                    {lo.x(), lo.y(), lo.z()},
                    {hi.x(), lo.y(), lo.z()},
                    {hi.x(), lo.y(), hi.z()}},
                   {Eigen::Vector3f(lo.x(), hi.y(), hi.z()),
                    {lo.x(), hi.y(), lo.z()},
                    {hi.x(), hi.y(), lo.z()},
                    {hi.x(), hi.y(), hi.z()}},
                   Part::kBody, m);
  };
  add_box(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(1, 0.3f, 0.4f));
  add_box(Eigen::Vector3f(0, 0.3f, 0), Eigen::Vector3f(0.3f, 1.5f, 0.4f));
  add_box(Eigen::Vector3f(0.6f, 0, 0.4f), Eigen::Vector3f(0.9f, 0.2f, 1.2f));  // breaks the mirror symmetries
  return m;
}

TEST_F(LightFieldRenderTest, TenNonEmptyDistinctSilhouettes) {
  const std::vector<Image> silhouettes = light_field_silhouettes(*renderer_, l_shape());
  ASSERT_EQ(silhouettes.size(), 10u);
  for (size_t i = 0; i < silhouettes.size(); ++i) {
    const Image& s = silhouettes[i];
    EXPECT_EQ(s.width, 128);
    EXPECT_EQ(s.height, 128);
    EXPECT_EQ(s.channels, 1);
    size_t on = 0;
    for (uint8_t v : s.pixels) on += v == 255;
    EXPECT_GT(on, 128u * 128u / 20u) << "view " << i;
    for (size_t j = 0; j < i; ++j) EXPECT_NE(s.pixels, silhouettes[j].pixels) << i << " equals " << j;
  }
}

TEST_F(LightFieldRenderTest, ViewCountAndSizeLimits) {
  const Mesh mesh = l_shape();
  const std::vector<Image> all = light_field_silhouettes(*renderer_, mesh, 10, 64);
  const std::vector<Image> first = light_field_silhouettes(*renderer_, mesh, 3, 64);
  ASSERT_EQ(first.size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(first[i].pixels, all[i].pixels);
  EXPECT_EQ(light_field_silhouettes(*renderer_, mesh, 1, kMaxLightFieldSize)[0].width, kMaxLightFieldSize);
  EXPECT_THROW(light_field_silhouettes(*renderer_, mesh, 0, 64), Error);
  EXPECT_THROW(light_field_silhouettes(*renderer_, mesh, 11, 64), Error);
  EXPECT_THROW(light_field_silhouettes(*renderer_, mesh, 10, kMaxLightFieldSize + 1), Error);
  EXPECT_THROW(light_field_silhouettes(*renderer_, Mesh{}, 10, 64), Error);
}

}  // namespace
}  // namespace procspace
