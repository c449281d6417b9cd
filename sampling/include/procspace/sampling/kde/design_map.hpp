// The design-space map of Talton et al. (2008 §5, 2009 §4), Qt-free: PCA plane Pi of the landmarks, the
// manifold M(x) interpolating them, a k-center overview, adaptive refinement with transient landmarks and
// non-overlapping icon placement. A widget only draws what visible_icons() returns.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {

struct MapOptions {
  size_t refine_threshold = 8;  // k of 2008 §5.1: fewer landmarks in view -> add transient ones
  // Target number of icons in view (2008 §5.2); 0: as many as fit at kTargetSpacing icon sides apart.
  size_t target_icons = 0;
  double icon_px = 96.0;     // icon side in pixels; icons are axis-aligned squares centred on their point
  double local_alpha = 1.0;  // alpha of Sigma_0 at zoom 1; alpha = local_alpha / zoom (2009 §6.1)
  int local_k = 0;           // k of Sigma_0; 0 means 10 d
  int refine_attempts = 64;  // local samples tried per refinement before Poisson-disk placement
  int placement_rounds = 3;  // rounds of Poisson-disk darts that may find no free spot (2008 §5.2 cap)
  int darts = 256;           // Poisson-disk candidate positions per new icon
  uint64_t seed = 1;
};

// A screen rectangle in pixels.
struct Viewport {
  double width_px = 800.0;
  double height_px = 600.0;
};

// An axis-aligned rectangle on Pi.
struct MapRegion {
  Eigen::Vector2d min;
  Eigen::Vector2d max;
  bool contains(const Eigen::Vector2d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct MapLandmark {
  Eigen::VectorXd params;    // normalized, [0,1]^d
  Eigen::Vector2d position;  // on Pi
  bool transient = false;    // sampled in this session only (2008 §5.1)
};

struct MapIcon {
  size_t landmark = 0;       // index into DesignMap::landmarks()
  Eigen::Vector2d position;  // on Pi
  Eigen::Vector2d screen;    // pixel centre in the viewport (x right, y down)
  Eigen::VectorXd params;    // normalized parameters to render
  bool transient = false;
};

// What one refresh of the view placed (2008 §5.1-5.2, 2009 §4.2).
struct MapRefresh {
  std::vector<MapIcon> icons;
  size_t target = 0;   // the target number of icons for this view
  size_t refined = 0;  // transient landmarks added by refinement (2008 §5.1)
  size_t sampled = 0;  // transient landmarks added at Poisson-disk positions for icons
  int rounds = 0;      // placement rounds whose darts found no free position
  // The target was missed: every round's darts ran out (the view is too crowded to place more).
  bool exhausted() const { return icons.size() < target; }
};

class DesignMap {
 public:
  // Icons are targeted at this many icon sides apart (centre to centre) when MapOptions::target_icons is 0.
  static constexpr double kTargetSpacing = 1.2;

  // Landmarks are the density's landmarks, placed at their projections. Throws ParamError for bad options.
  DesignMap(std::shared_ptr<const KernelDensity> density, MapOptions options = {});

  const KernelDensity& density() const { return *density_; }
  const MapOptions& options() const { return options_; }
  const std::vector<MapLandmark>& landmarks() const { return landmarks_; }
  size_t permanent_count() const { return permanent_; }

  // P_perp: orthogonal projection onto the two dominant principal directions, about the landmark mean.
  Eigen::Vector2d project(const Eigen::VectorXd& x) const;
  const Eigen::Matrix<double, Eigen::Dynamic, 2>& plane() const { return basis_; }  // d by 2, orthonormal
  // M(y) = sum_i phi(|y - ybar_i|) x_i / sum_i phi with phi(r) = r^-3 (2008 §5), over permanent and transient
  // landmarks; exactly x_i at ybar_i (the singularity is the interpolation condition).
  Eigen::VectorXd manifold(const Eigen::Vector2d& y) const;
  // Permanent landmarks in greedy k-center order (Gonzalez 1985, a 2-approximation like Feder-Greene's):
  // the first k indices are the semantic overview of 2009 §4.1.
  std::vector<size_t> overview(size_t k) const;
  // Moves a landmark on the map (the semantic layout of 2009 §4.1); M(y) and the zoom-1 extent follow.
  void set_position(size_t landmark, const Eigen::Vector2d& position);
  // The bounding box of the permanent landmarks' positions.
  MapRegion extent() const { return {extent_min_, extent_max_}; }

  // zoom = 1 fits every permanent landmark in the viewport; zoom 2 shows half the width.
  MapRegion visible_region(const Eigen::Vector2d& centre, double zoom, const Viewport& viewport) const;
  Eigen::Vector2d to_screen(const Eigen::Vector2d& y, const Eigen::Vector2d& centre, double zoom,
                            const Viewport& viewport) const;
  Eigen::Vector2d from_screen(const Eigen::Vector2d& px, const Eigen::Vector2d& centre, double zoom,
                              const Viewport& viewport) const;
  // options().target_icons, or floor(W / (1.2 s)) floor(H / (1.2 s)) for icon side s (at least 1).
  size_t target_icons(const Viewport& viewport) const;

  // One refresh of the view (2008 §5, 2009 §4.2): refines a region with fewer than k landmarks, then places
  // icons wholly in view without overlap: permanent landmarks in a per-session shuffled order, then
  // transient ones in creation order; while below the target, new transient landmarks sampled near M(centre)
  // (local_kernel at this zoom) at the free Poisson-disk dart nearest their projection, for at most
  // placement_rounds rounds of darts that find no free position. Transient landmarks stay for the session.
  // centre is copied: it may be a landmark's position, and landmarks are added.
  MapRefresh refresh(Eigen::Vector2d centre, double zoom, const Viewport& viewport);
  std::vector<MapIcon> visible_icons(const Eigen::Vector2d& centre, double zoom, const Viewport& viewport) {
    return refresh(centre, zoom, viewport).icons;
  }
  // Adds a session-only landmark (e.g. a model edited with sliders, 2008 §7) at its projection or a position.
  size_t add_transient(const Eigen::VectorXd& params);
  size_t add_transient(const Eigen::VectorXd& params, const Eigen::Vector2d& position);

  // Sigma_0 of the local samples around x0 at this zoom (2009 §6.1): alpha = local_alpha / zoom and the
  // covariance scaled by 1 / zoom^2, so alternatives differ from x0 in proportion to the view. Throws
  // ParamError for a bad x0 or zoom.
  Kernel local_kernel(const Eigen::VectorXd& x0, double zoom) const;

  // Constraints applied to every local sample (2009 §4.3, §6.2).
  void set_constraints(Constraints constraints);
  const Constraints& constraints() const { return constraints_; }

 private:
  std::shared_ptr<const KernelDensity> density_;
  MapOptions options_;
  Eigen::VectorXd mean_;
  Eigen::Matrix<double, Eigen::Dynamic, 2> basis_;
  std::vector<MapLandmark> landmarks_;
  size_t permanent_ = 0;
  std::vector<size_t> shuffled_;  // permanent landmarks in this session's placement order (2008 §5.2)
  Eigen::Vector2d extent_min_, extent_max_;
  Constraints constraints_;
  Rng rng_;

  double pixels_per_unit(double zoom, const Viewport& viewport) const;
  Kernel local_kernel_near(const Eigen::Vector2d& y, double zoom) const;
};

// Greedy k-center (Gonzalez): starts at the point nearest the mean, then repeatedly adds the point farthest
// from those chosen. points: N by d. Returns min(k, N) row indices in selection order.
std::vector<size_t> greedy_k_center(const Eigen::MatrixXd& points, size_t k);

}  // namespace procspace::kde
