// One user's session on the design map (Talton et al. 2008 §5, 2009 §4), Qt-free: pan and zoom over the
// kde::DesignMap of the landmarks, hover -> M(y), icons whose params respect the constraints (conditional
// samples, 2009 §6.2). The explorer's map pane and `procspace map` both draw what this returns.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "procspace/sampling/kde/design_map.hpp"
#include "procspace/sampling/kde/landmark_store.hpp"

namespace procspace::kde {

class MapSession {
 public:
  static constexpr double kMinZoom = 0.5;
  static constexpr double kMaxZoom = 64.0;

  // Above this many landmarks the map's density takes the lambda = 1 diagonal path (2009 Appendix A): the
  // full bandwidths meet the build (3 s), local sample and refresh goals at N = 2000, d = 100
  // (docs/BENCHMARKS.md, "Full adaptive KDE").
  static constexpr Eigen::Index kMaxFullBandwidthLandmarks = 2000;
  // The KDE options the map uses for `landmarks` landmarks: adaptive, diagonal beyond the limit above.
  static KdeOptions kde_options_for(Eigen::Index landmarks);

  // landmarks: N by d, normalized (LandmarkStore::normalized). Throws ParamError for an empty or bad set.
  explicit MapSession(const Eigen::MatrixXd& landmarks, MapOptions map = {})
      : MapSession(landmarks, kde_options_for(landmarks.rows()), map) {}
  MapSession(const Eigen::MatrixXd& landmarks, KdeOptions kde, MapOptions map);
  // The map of the store's landmarks of `model` (oldest first), each at its semantic-layout position if the
  // store has one (2009 §4.1), else at its projection. Reads only. Throws like LandmarkStore::list.
  static std::unique_ptr<MapSession> open(const LandmarkStore& store, const ProceduralModel& model,
                                          MapOptions map = {});

  void set_viewport(double width_px, double height_px);  // throws ParamError unless both are positive
  const Viewport& viewport() const { return viewport_; }
  const Eigen::Vector2d& centre() const { return centre_; }
  double zoom() const { return zoom_; }
  void set_zoom(double zoom);  // clamped to [kMinZoom, kMaxZoom], about the viewport centre
  // Multiplies the zoom by `factor`, keeping the map point under pixel `px` under it.
  void zoom_at(double factor, const Eigen::Vector2d& px);
  void pan(const Eigen::Vector2d& delta_px);  // a drag by delta_px: the map moves with the cursor
  void set_view(const Eigen::Vector2d& centre, double zoom);

  Eigen::Vector2d to_map(const Eigen::Vector2d& px) const;    // pixel -> point of the plane Pi
  Eigen::Vector2d to_screen(const Eigen::Vector2d& y) const;  // point of Pi -> pixel
  // M(y) at the pixel (2008 §5) with the constrained parameters set to their values, in [0,1]^d.
  Eigen::VectorXd params_at(const Eigen::Vector2d& px) const;
  // The current view's refresh (DesignMap::refresh: refinement, Poisson-disk placement). An icon whose
  // landmark breaks a constraint shows a local sample conditioned on the constraints instead (2009 §6.1-6.2),
  // drawn once per landmark and constraint set. The same view again returns the same refresh: nothing new
  // is sampled until the view, the constraints or the landmarks change.
  MapRefresh refresh();
  std::vector<MapIcon> icons() { return refresh().icons; }

  // Constrained parameters (normalized values); throws ParamError for a bad index or value.
  void set_constraints(Constraints constraints);
  const Constraints& constraints() const { return map_.constraints(); }
  bool satisfies(const Eigen::VectorXd& params, double tolerance = 1e-9) const;

  // Layout mode (2009 §4.1): puts permanent landmark i at `position` on Pi; M(y) and the zoom-1 extent
  // follow. The caller stores it (LandmarkStore::set_layout with store_id(i)). Throws ParamError for a bad
  // index.
  void move_landmark(size_t landmark, const Eigen::Vector2d& position);
  // The store id of permanent landmark i (open()), or -1 for a session built from a matrix.
  int64_t store_id(size_t landmark) const;

  // A model saved in any interface joins the map at once, as a session landmark (the store keeps it).
  size_t add_landmark(const Eigen::VectorXd& params);
  const DesignMap& map() const { return map_; }
  DesignMap& map() { return map_; }
  size_t dimensions() const { return map_.density().dim(); }

 private:
  std::shared_ptr<const KernelDensity> density_;
  DesignMap map_;
  Viewport viewport_;
  Eigen::Vector2d centre_ = Eigen::Vector2d::Zero();
  double zoom_ = 1.0;
  std::vector<int64_t> ids_;  // store ids of the permanent landmarks (open())
  std::map<size_t, Eigen::VectorXd> conditioned_;
  using ViewKey = std::array<double, 6>;  // centre, zoom, viewport, landmark count
  ViewKey view_key() const;
  std::optional<std::pair<ViewKey, MapRefresh>>
      last_;  // landmark -> its conditional sample (this constraint set)
  Rng rng_;
};

}  // namespace procspace::kde
