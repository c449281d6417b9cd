// The Qt-free design-space map (Talton et al. 2008 §5, 2009 §4).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <memory>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/design_map.hpp"

namespace procspace::kde {
namespace {

std::shared_ptr<const KernelDensity> clustered(int per_cluster, int d, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd x(3 * per_cluster, d);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < per_cluster; ++i)
      for (int s = 0; s < d; ++s)
        x(c * per_cluster + i, s) =
            std::clamp((s % 3 == c ? 0.8 : 0.2) + 0.03 * standard_normal(rng), 0.0, 1.0);
  return std::make_shared<const KernelDensity>(x, KdeOptions{});
}

TEST(KdeDesignMap, ManifoldInterpolatesLandmarks) {
  const DesignMap map(clustered(10, 6, 1));
  for (size_t i = 0; i < map.permanent_count(); ++i) {
    const MapLandmark& l = map.landmarks()[i];
    EXPECT_TRUE(map.manifold(l.position).isApprox(l.params, 1e-12));
    EXPECT_LT((map.manifold(l.position + Eigen::Vector2d(1e-7, 0.0)) - l.params).norm(), 1e-4);  // continuous
  }
  // Between landmarks M is a convex combination: inside [0,1]^d.
  const Eigen::VectorXd m = map.manifold(Eigen::Vector2d(0.01, -0.02));
  EXPECT_TRUE((m.array() >= 0.0).all() && (m.array() <= 1.0).all());
}

TEST(KdeDesignMap, ProjectionIsOntoOrthonormalDominantPlane) {
  const DesignMap map(clustered(10, 6, 2));
  const auto& p = map.plane();
  EXPECT_NEAR((p.transpose() * p - Eigen::Matrix2d::Identity()).norm(), 0.0, 1e-10);
  const Eigen::VectorXd mean = map.density().landmarks().colwise().mean().transpose();
  EXPECT_NEAR(map.project(mean).norm(), 0.0, 1e-12);
}

TEST(KdeDesignMap, KCenterPicksSpreadPoints) {
  const DesignMap map(clustered(10, 6, 3));
  const std::vector<size_t> o = map.overview(3);
  ASSERT_EQ(o.size(), 3u);
  std::vector<bool> cluster_seen(3, false);
  for (size_t i : o) cluster_seen[i / 10] = true;
  EXPECT_TRUE(cluster_seen[0] && cluster_seen[1] && cluster_seen[2]);
  // 2-approximation of the k-center radius, checked against brute force on a small set.
  Rng rng(4);
  Eigen::MatrixXd x(12, 2);
  for (int i = 0; i < 12; ++i) x.row(i) << uniform01(rng), uniform01(rng);
  auto radius = [&](const std::vector<size_t>& c) {
    double r = 0.0;
    for (int i = 0; i < 12; ++i) {
      double best = 1e9;
      for (size_t j : c) best = std::min(best, (x.row(i) - x.row(static_cast<Eigen::Index>(j))).norm());
      r = std::max(r, best);
    }
    return r;
  };
  double optimum = 1e9;
  for (size_t a = 0; a < 12; ++a)
    for (size_t b = a + 1; b < 12; ++b)
      for (size_t c = b + 1; c < 12; ++c) optimum = std::min(optimum, radius({a, b, c}));
  EXPECT_LE(radius(greedy_k_center(x, 3)), 2.0 * optimum + 1e-12);
}

// Every icon lies wholly in the viewport and no two overlap.
void expect_icons_apart_and_in_view(const std::vector<MapIcon>& icons, const MapOptions& o,
                                    const Viewport& vp) {
  const double half = 0.5 * o.icon_px - 1e-6;
  for (size_t a = 0; a < icons.size(); ++a) {
    EXPECT_GE(icons[a].screen.x(), half);
    EXPECT_LE(icons[a].screen.x(), vp.width_px - half);
    EXPECT_GE(icons[a].screen.y(), half);
    EXPECT_LE(icons[a].screen.y(), vp.height_px - half);
    for (size_t b = a + 1; b < icons.size(); ++b)
      EXPECT_GE((icons[a].screen - icons[b].screen).cwiseAbs().maxCoeff(), o.icon_px - 1e-9);
  }
}

TEST(KdeDesignMap, IconsNeverOverlapAndStayInView) {
  MapOptions o;
  o.target_icons = 20;
  o.icon_px = 80;
  DesignMap map(clustered(30, 8, 5), o);
  const Viewport vp{800, 600};
  for (double zoom : {1.0, 2.0, 4.0, 16.0}) {
    const Eigen::Vector2d centre = map.landmarks()[0].position;
    const std::vector<MapIcon> icons = map.visible_icons(centre, zoom, vp);
    EXPECT_LE(icons.size(), o.target_icons);
    EXPECT_FALSE(icons.empty());
    expect_icons_apart_and_in_view(icons, o, vp);
    for (const MapIcon& i : icons) EXPECT_TRUE(map.visible_region(centre, zoom, vp).contains(i.position));
  }
}

TEST(KdeDesignMap, TargetFollowsTheViewAndIconSize) {
  MapOptions o;  // 96 px icons, 1.2 icon sides apart: 6 x 5 in 800 x 600
  EXPECT_EQ(DesignMap(clustered(5, 4, 1), o).target_icons({800, 600}), 30u);
  EXPECT_EQ(DesignMap(clustered(5, 4, 1), o).target_icons({100, 100}), 1u);
  o.target_icons = 7;
  EXPECT_EQ(DesignMap(clustered(5, 4, 1), o).target_icons({800, 600}), 7u);
}

// An empty spot far from every landmark at zoom 8, a crowd of 300 landmarks at zoom 1 and 4: each view
// reaches the target, or says that the placement rounds ran out, and shows at least 20 icons in 800 x 600.
TEST(KdeDesignMap, IconCountsReachTheTargetOverEmptyAndCrowdedViews) {
  const Viewport vp{800, 600};
  const MapOptions o;
  DesignMap sparse(clustered(10, 6, 11), o);
  DesignMap crowded(clustered(100, 6, 12), o);
  const Eigen::Vector2d crowd = crowded.landmarks()[0].position;
  struct View {
    DesignMap* map;
    Eigen::Vector2d centre;
    double zoom;
  };
  for (const View& v : {View{&sparse, {5.0, 5.0}, 8.0}, View{&sparse, {0.0, 0.0}, 1.0},
                        View{&crowded, crowd, 1.0}, View{&crowded, crowd, 4.0}}) {
    const MapRefresh r = v.map->refresh(v.centre, v.zoom, vp);
    EXPECT_EQ(r.target, 30u);
    EXPECT_GE(r.icons.size(), 20u) << "zoom " << v.zoom;
    if (r.exhausted())
      EXPECT_EQ(r.rounds, o.placement_rounds);  // the report is honest: every round's darts failed
    else
      EXPECT_EQ(r.icons.size(), r.target);
    expect_icons_apart_and_in_view(r.icons, o, vp);
    // Landmarks first, then transient ones; every new one in view.
    const auto first_transient =
        std::find_if(r.icons.begin(), r.icons.end(), [](const MapIcon& i) { return i.transient; });
    EXPECT_TRUE(std::none_of(first_transient, r.icons.end(), [](const MapIcon& i) { return !i.transient; }));
  }
}

TEST(KdeDesignMap, SameSeedSameMap) {
  auto views = [](uint64_t seed) {
    MapOptions o;
    o.seed = seed;
    DesignMap map(clustered(10, 6, 13), o);
    const Viewport vp{800, 600};
    std::vector<MapIcon> all;
    for (double zoom : {1.0, 2.0, 8.0}) {
      const std::vector<MapIcon> icons = map.visible_icons(map.landmarks()[4].position, zoom, vp);
      all.insert(all.end(), icons.begin(), icons.end());
    }
    return all;
  };
  const std::vector<MapIcon> a = views(3), b = views(3), c = views(4);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].landmark, b[i].landmark);
    EXPECT_EQ(a[i].screen, b[i].screen);
    EXPECT_EQ(a[i].params, b[i].params);
  }
  bool differ = a.size() != c.size();
  for (size_t i = 0; !differ && i < a.size(); ++i) differ = a[i].params != c[i].params;
  EXPECT_TRUE(differ) << "another seed gives another map";
}

// 2008 §5.1: a view onto which fewer than k landmarks project gets transient ones until it has k, even
// when the icon target is smaller; they stay in the session.
TEST(KdeDesignMap, RefinementBringsAThinViewToKLandmarks) {
  MapOptions o;
  o.refine_threshold = 10;
  o.target_icons = 3;
  DesignMap map(clustered(10, 6, 6), o);
  const Viewport vp{800, 600};
  const Eigen::Vector2d centre = map.landmarks()[2].position;
  const MapRegion view = map.visible_region(centre, 16.0, vp);
  auto in_view = [&] {
    return std::count_if(map.landmarks().begin(), map.landmarks().end(),
                         [&](const MapLandmark& l) { return view.contains(l.position); });
  };
  const auto before = in_view();
  ASSERT_LT(before, 10);
  const MapRefresh r = map.refresh(centre, 16.0, vp);
  EXPECT_EQ(r.refined, size_t(10 - before));
  EXPECT_EQ(in_view(), 10 + std::ptrdiff_t(r.sampled));  // and those placed for icons, apart
  EXPECT_EQ(r.icons.size(), 3u);
  EXPECT_EQ(map.refresh(centre, 16.0, vp).refined, 0u);  // the view has its k now
}

TEST(KdeDesignMap, RefinementAddsSessionLandmarksThatStay) {
  MapOptions o;
  o.refine_threshold = 6;
  o.target_icons = 8;
  DesignMap map(clustered(10, 6, 6), o);
  const Viewport vp{800, 600};
  const size_t before = map.landmarks().size();
  // Zoomed far into an empty spot: refinement must add transient landmarks there.
  const Eigen::Vector2d empty_spot(5.0, 5.0);
  const std::vector<MapIcon> first = map.visible_icons(empty_spot, 8.0, vp);
  EXPECT_GT(map.landmarks().size(), before);
  EXPECT_FALSE(first.empty());
  for (const MapIcon& i : first) {
    EXPECT_TRUE(i.transient);
    EXPECT_TRUE((i.params.array() >= 0.0).all() && (i.params.array() <= 1.0).all());
  }
  // Returning to the view shows the same icons and adds nothing (once placed, an icon stays).
  const size_t after = map.landmarks().size();
  const std::vector<MapIcon> second = map.visible_icons(empty_spot, 8.0, vp);
  EXPECT_EQ(map.landmarks().size(), after);
  ASSERT_EQ(second.size(), first.size());
  for (size_t i = 0; i < first.size(); ++i) EXPECT_EQ(first[i].landmark, second[i].landmark);
}

TEST(KdeDesignMap, PlacedIconsAreWhollyInView) {
  MapOptions o;
  o.refine_threshold = 6;
  o.icon_px = 150;  // a wide margin: uniform positions over the whole view would cross it most of the time
  DesignMap map(clustered(10, 6, 6), o);
  const Viewport vp{800, 600};
  const std::vector<MapIcon> icons = map.visible_icons(Eigen::Vector2d(5.0, 5.0), 8.0, vp);  // empty spot
  ASSERT_GE(icons.size(), 3u);
  const double half = 0.5 * o.icon_px - 1e-6;
  for (const MapIcon& i : icons) {
    EXPECT_TRUE(i.transient);
    EXPECT_GE(i.screen.x(), half);
    EXPECT_LE(i.screen.x(), vp.width_px - half);
    EXPECT_GE(i.screen.y(), half);
    EXPECT_LE(i.screen.y(), vp.height_px - half);
  }
}

TEST(KdeDesignMap, LandmarksComeFirstAndScreenMappingRoundTrips) {
  DesignMap map(clustered(10, 6, 7));
  const Viewport vp{640, 480};
  const Eigen::Vector2d c(0.0, 0.0);
  const std::vector<MapIcon> icons = map.visible_icons(c, 1.0, vp);
  ASSERT_FALSE(icons.empty());
  EXPECT_FALSE(icons.front().transient);
  const Eigen::Vector2d y(0.05, -0.03);
  EXPECT_TRUE(map.from_screen(map.to_screen(y, c, 1.5, vp), c, 1.5, vp).isApprox(y, 1e-12));
}

}  // namespace
}  // namespace procspace::kde
