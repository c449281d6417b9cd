// A session on the design map: pan/zoom round trips, hover gives M(y) in [0,1]^d, icons respect the
// constraints.
#include "procspace/sampling/kde/map_session.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <random>

#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace::kde {
namespace {

Eigen::MatrixXd random_landmarks(int n, int d, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  return Eigen::MatrixXd::NullaryExpr(n, d, [&] { return u(rng); });
}

MapSession make_model() {
  MapSession m(random_landmarks(30, 5, 3));
  m.set_viewport(800, 600);
  return m;
}

TEST(MapSession, LargeLandmarkSetsTakeTheDiagonalPath) {
  EXPECT_FALSE(MapSession::kde_options_for(9).diagonal);
  EXPECT_FALSE(MapSession::kde_options_for(2000).diagonal);  // the goal's N = 2000 keeps full bandwidths
  EXPECT_FALSE(MapSession::kde_options_for(MapSession::kMaxFullBandwidthLandmarks).diagonal);
  EXPECT_TRUE(MapSession::kde_options_for(MapSession::kMaxFullBandwidthLandmarks + 1).diagonal);
  MapSession m(random_landmarks(MapSession::kMaxFullBandwidthLandmarks + 50, 5, 4));
  m.set_viewport(800, 600);
  EXPECT_FALSE(m.icons().empty());
}

TEST(MapSession, PanAndZoomRoundTrip) {
  MapSession m = make_model();
  const Eigen::Vector2d px(123.0, 456.0);
  EXPECT_LT((m.to_screen(m.to_map(px)) - px).norm(), 1e-9);
  const Eigen::Vector2d centre = m.centre();
  m.pan({40.0, -25.0});
  EXPECT_GT((m.centre() - centre).norm(), 0.0);
  m.pan({-40.0, 25.0});
  EXPECT_LT((m.centre() - centre).norm(), 1e-12);
  // A drag moves the map with the cursor: the point under the press ends under the release.
  const Eigen::Vector2d grabbed = m.to_map(px);
  m.pan({30.0, 10.0});
  EXPECT_LT((m.to_map(px + Eigen::Vector2d(30.0, 10.0)) - grabbed).norm(), 1e-12);
  // Zoom about a pixel keeps the map point under it, and zooming back restores the view.
  const Eigen::Vector2d anchor = m.to_map(px);
  const Eigen::Vector2d before = m.centre();
  m.zoom_at(2.0, px);
  EXPECT_NEAR(m.zoom(), 2.0, 1e-12);
  EXPECT_LT((m.to_map(px) - anchor).norm(), 1e-12);
  m.zoom_at(0.5, px);
  EXPECT_NEAR(m.zoom(), 1.0, 1e-12);
  EXPECT_LT((m.centre() - before).norm(), 1e-12);
  m.set_zoom(1e6);
  EXPECT_EQ(m.zoom(), MapSession::kMaxZoom);
  EXPECT_THROW(m.set_viewport(0, 10), ParamError);
}

TEST(MapSession, HoverGivesManifoldParamsInTheUnitCube) {
  MapSession m = make_model();
  for (double x : {-500.0, 0.0, 400.0, 1500.0})
    for (double y : {-300.0, 300.0, 900.0}) {
      const Eigen::VectorXd p = m.params_at({x, y});
      ASSERT_EQ(p.size(), 5);
      EXPECT_TRUE((p.array() >= 0.0).all() && (p.array() <= 1.0).all()) << p.transpose();
      EXPECT_TRUE(p.allFinite());
    }
  // At a landmark's own position M interpolates it exactly (2008 §5).
  const MapLandmark& l = m.map().landmarks()[0];
  EXPECT_LT((m.params_at(m.to_screen(l.position)) - l.params).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(MapSession, IconsRespectTheConstraints) {
  MapSession m = make_model();
  const std::vector<MapIcon> free = m.icons();
  ASSERT_FALSE(free.empty());
  m.set_constraints({{1, 0.2}, {3, 0.85}});
  for (int view = 0; view < 3; ++view) {
    const std::vector<MapIcon> icons = m.icons();
    ASSERT_FALSE(icons.empty());
    for (const MapIcon& icon : icons) {
      EXPECT_NEAR(icon.params[1], 0.2, 1e-9);
      EXPECT_NEAR(icon.params[3], 0.85, 1e-9);
      EXPECT_TRUE((icon.params.array() >= 0.0).all() && (icon.params.array() <= 1.0).all());
    }
    const Eigen::VectorXd hover = m.params_at({200.0, 200.0});
    EXPECT_NEAR(hover[1], 0.2, 1e-12);
    m.zoom_at(3.0, {400.0, 300.0});  // refinement adds transient landmarks, also constrained
  }
  EXPECT_THROW(m.set_constraints({{7, 0.5}}), ParamError);
  m.set_constraints({});
  EXPECT_TRUE(m.satisfies(free[0].params));
}

// A session opened from a store puts each landmark at its layout position (M(y) there is the landmark), and
// the transient landmarks it samples are never written to the store (2008 §5.1).
TEST(MapSession, OpensTheStoredLayoutAndNeverWritesTransientLandmarks) {
  const ProceduralModel& containers = model("containers");
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("procspace_map_session_" + std::to_string(::getpid()) + ".sqlite"))
                               .string();
  std::filesystem::remove(path);
  LandmarkStore store(path);
  store.seed_presets(containers);
  const std::vector<StoredLandmark> rows = store.list(containers);
  const Eigen::Vector2d far(3.0, -2.0);
  store.set_layout(rows[2].id, far);
  const size_t stored = store.count(containers.name());

  const std::unique_ptr<MapSession> session = MapSession::open(store, containers);
  EXPECT_EQ(session->store_id(2), rows[2].id);
  EXPECT_EQ(session->map().landmarks()[2].position, far);
  const Eigen::VectorXd unit = store.normalized(containers).row(2).transpose();
  EXPECT_LT((session->map().manifold(far) - unit).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(session->map().extent().contains(far));  // zoom 1 fits the moved landmark
  session->set_viewport(800, 600);
  session->set_view(far, 8.0);
  const MapRefresh r = session->refresh();
  EXPECT_GT(r.refined + r.sampled, 0u);
  EXPECT_EQ(store.count(containers.name()), stored);
  // A layout move in the session (the explorer stores it too) changes M(y) at once.
  session->move_landmark(0, {-4.0, 4.0});
  EXPECT_EQ(session->map().landmarks()[0].position, Eigen::Vector2d(-4.0, 4.0));
  EXPECT_THROW(session->move_landmark(session->map().permanent_count(), {0.0, 0.0}), ParamError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace procspace::kde
