#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/design_map.hpp"

namespace procspace::kde {
namespace {

constexpr double kZeroDistanceSq = 1e-24;

// The Poisson-disk test for square icons of this side: p is at least one side from every taken position in
// the max norm, so the squares centred there do not overlap.
bool is_free(const std::vector<Eigen::Vector2d>& taken, const Eigen::Vector2d& p, double side) {
  for (const Eigen::Vector2d& q : taken)
    if ((p - q).cwiseAbs().maxCoeff() < side) return false;
  return true;
}

}  // namespace

std::vector<size_t> greedy_k_center(const Eigen::MatrixXd& points, size_t k) {
  const auto n = static_cast<size_t>(points.rows());
  std::vector<size_t> chosen;
  if (n == 0 || k == 0) return chosen;
  const Eigen::RowVectorXd mean = points.colwise().mean();
  Eigen::Index first = 0;
  (points.rowwise() - mean).rowwise().squaredNorm().minCoeff(&first);
  Eigen::VectorXd dist = Eigen::VectorXd::Constant(points.rows(), std::numeric_limits<double>::infinity());
  size_t next = static_cast<size_t>(first);
  while (chosen.size() < std::min(k, n)) {
    chosen.push_back(next);
    const Eigen::RowVectorXd c = points.row(static_cast<Eigen::Index>(next));
    dist = dist.cwiseMin((points.rowwise() - c).rowwise().squaredNorm());
    Eigen::Index far = 0;
    dist.maxCoeff(&far);  // the point worst covered by the chosen centres
    next = static_cast<size_t>(far);
  }
  return chosen;
}

DesignMap::DesignMap(std::shared_ptr<const KernelDensity> density, MapOptions options)
    : density_(std::move(density)), options_(options), rng_(options.seed) {
  if (!density_) throw ParamError("DesignMap: no density");
  if (!(options_.icon_px > 0.0)) throw ParamError("DesignMap: icon_px must be positive");
  if (!(options_.local_alpha > 0.0)) throw ParamError("DesignMap: local_alpha must be positive");
  if (options_.placement_rounds < 0 || options_.darts < 1 || options_.refine_attempts < 0)
    throw ParamError("DesignMap: placement_rounds and refine_attempts must be >= 0, darts >= 1");
  const Eigen::MatrixXd& x = density_->landmarks();
  const auto d = x.cols();
  // Pi: the two dominant eigenvectors of the recentred landmarks' covariance (2008 §5).
  mean_ = x.colwise().mean().transpose();
  const Eigen::MatrixXd centred = x.rowwise() - mean_.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(centred.transpose() * centred /
                                                           static_cast<double>(x.rows()));
  basis_ = Eigen::Matrix<double, Eigen::Dynamic, 2>::Zero(d, 2);
  basis_.col(0) = eig.eigenvectors().col(d - 1);
  if (d >= 2) basis_.col(1) = eig.eigenvectors().col(d - 2);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Eigen::VectorXd p = x.row(i).transpose();
    landmarks_.push_back({p, project(p), false});
  }
  permanent_ = landmarks_.size();
  // 2008 §5.2 shuffles the landmarks in view; one order per session keeps the icons still while panning.
  shuffled_.resize(permanent_);
  std::iota(shuffled_.begin(), shuffled_.end(), size_t{0});
  for (size_t i = permanent_; i > 1; --i)
    std::swap(shuffled_[i - 1], shuffled_[static_cast<size_t>(uniform01(rng_) * static_cast<double>(i))]);
  set_position(0, landmarks_[0].position);  // computes the extent
}

Eigen::Vector2d DesignMap::project(const Eigen::VectorXd& x) const {
  if (x.size() != mean_.size())
    throw ParamError(fmt::format("DesignMap: point has {} parameters, the map {}", x.size(), mean_.size()));
  return basis_.transpose() * (x - mean_);  // xbar = P_perp x (2008 §5)
}

Eigen::VectorXd DesignMap::manifold(const Eigen::Vector2d& y) const {
  double min_sq = std::numeric_limits<double>::infinity();
  for (const MapLandmark& l : landmarks_) {
    const double r2 = (y - l.position).squaredNorm();
    if (r2 <= kZeroDistanceSq) return l.params;  // M(xbar_i) = x_i
    min_sq = std::min(min_sq, r2);
  }
  // phi(r) = r^-3, scaled by r_min^3 so the nearest weight is 1 and none overflows.
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(mean_.size());
  double total = 0.0;
  for (const MapLandmark& l : landmarks_) {
    const double w = std::pow(min_sq / (y - l.position).squaredNorm(), 1.5);
    sum += w * l.params;
    total += w;
  }
  return sum / total;
}

std::vector<size_t> DesignMap::overview(size_t k) const {
  return greedy_k_center(density_->landmarks(), k);
}

void DesignMap::set_position(size_t landmark, const Eigen::Vector2d& position) {
  if (landmark >= landmarks_.size())
    throw ParamError(fmt::format("DesignMap: no landmark {} (have {})", landmark, landmarks_.size()));
  landmarks_[landmark].position = position;
  extent_min_ = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  extent_max_ = -extent_min_;
  for (size_t i = 0; i < permanent_; ++i) {
    extent_min_ = extent_min_.cwiseMin(landmarks_[i].position);
    extent_max_ = extent_max_.cwiseMax(landmarks_[i].position);
  }
}

double DesignMap::pixels_per_unit(double zoom, const Viewport& viewport) const {
  if (!(zoom > 0.0)) throw ParamError(fmt::format("DesignMap: zoom must be positive, got {}", zoom));
  if (!(viewport.width_px > 0.0 && viewport.height_px > 0.0))
    throw ParamError(
        fmt::format("DesignMap: viewport {}x{} is empty", viewport.width_px, viewport.height_px));
  // A 10% margin around the permanent landmarks at zoom 1; a single point gets a unit extent.
  const Eigen::Vector2d size = ((extent_max_ - extent_min_) * 1.2).cwiseMax(1e-3);
  return zoom * std::min(viewport.width_px / size.x(), viewport.height_px / size.y());
}

MapRegion DesignMap::visible_region(const Eigen::Vector2d& centre, double zoom,
                                    const Viewport& viewport) const {
  const double ppu = pixels_per_unit(zoom, viewport);
  const Eigen::Vector2d half(0.5 * viewport.width_px / ppu, 0.5 * viewport.height_px / ppu);
  return {centre - half, centre + half};
}

Eigen::Vector2d DesignMap::to_screen(const Eigen::Vector2d& y, const Eigen::Vector2d& centre, double zoom,
                                     const Viewport& viewport) const {
  const double ppu = pixels_per_unit(zoom, viewport);
  return {0.5 * viewport.width_px + (y.x() - centre.x()) * ppu,
          0.5 * viewport.height_px - (y.y() - centre.y()) * ppu};
}

Eigen::Vector2d DesignMap::from_screen(const Eigen::Vector2d& px, const Eigen::Vector2d& centre, double zoom,
                                       const Viewport& viewport) const {
  const double ppu = pixels_per_unit(zoom, viewport);
  return {centre.x() + (px.x() - 0.5 * viewport.width_px) / ppu,
          centre.y() - (px.y() - 0.5 * viewport.height_px) / ppu};
}

size_t DesignMap::add_transient(const Eigen::VectorXd& params) {
  return add_transient(params, project(params));
}

size_t DesignMap::add_transient(const Eigen::VectorXd& params, const Eigen::Vector2d& position) {
  if (params.size() != mean_.size() || !((params.array() >= 0.0).all() && (params.array() <= 1.0).all()))
    throw ParamError("DesignMap: a transient landmark needs d parameters in [0,1]");
  landmarks_.push_back({params, position, true});
  return landmarks_.size() - 1;
}

void DesignMap::set_constraints(Constraints constraints) {
  Rng probe(0);
  density_->sample_constrained(constraints, probe);  // validates indices and values
  constraints_ = std::move(constraints);
}

Kernel DesignMap::local_kernel(const Eigen::VectorXd& x0, double zoom) const {
  if (!(zoom > 0.0)) throw ParamError(fmt::format("DesignMap: zoom must be positive, got {}", zoom));
  // alpha = local_alpha / zoom (2009 §6.1). Sigma_0 of §5.1 cannot shrink below the spread of x0's nearest
  // landmarks however small alpha gets, so it is also scaled by the displayed extent squared, 1 / zoom^2:
  // alternatives differ from x0 in proportion to the view (2009 §4).
  const Kernel k = density_->local_kernel(x0, options_.local_alpha / zoom, options_.local_k);
  const double scale = 1.0 / (zoom * zoom);
  Kernel out = k.diagonal() ? make_diagonal_kernel(k.mean, scale * k.variances, 0.0)
                            : make_kernel(k.mean, scale * k.covariance, 0.0);
  out.lambda = k.lambda;
  return out;
}

Kernel DesignMap::local_kernel_near(const Eigen::Vector2d& y, double zoom) const {
  Eigen::VectorXd x0 = manifold(y);
  for (const Constraint& c : constraints_) x0[static_cast<Eigen::Index>(c.index)] = c.value;
  return local_kernel(x0, zoom);
}

size_t DesignMap::target_icons(const Viewport& viewport) const {
  if (options_.target_icons > 0) return options_.target_icons;
  const double spacing = kTargetSpacing * options_.icon_px;
  return std::max<size_t>(1, static_cast<size_t>(std::floor(viewport.width_px / spacing)) *
                                 static_cast<size_t>(std::floor(viewport.height_px / spacing)));
}

MapRefresh DesignMap::refresh(Eigen::Vector2d centre, double zoom, const Viewport& viewport) {
  const MapRegion region = visible_region(centre, zoom, viewport);
  const double side = options_.icon_px / pixels_per_unit(zoom, viewport);  // icon side on Pi
  // Icon centres keep half a side from the edges, so every icon is wholly in view.
  const Eigen::Vector2d size = region.max - region.min;
  const Eigen::Vector2d half = Eigen::Vector2d::Constant(0.5 * side).cwiseMin(0.5 * size);
  const MapRegion inner{region.min + half, region.max - half};
  MapRefresh out;
  out.target = target_icons(viewport);

  const MapRegion neighbourhood{region.min - size, region.max + size};
  size_t in_view = 0;
  bool near = false;
  for (const MapLandmark& l : landmarks_) {
    in_view += region.contains(l.position) ? 1 : 0;
    near = near || neighbourhood.contains(l.position);
  }
  // Every new transient landmark is a local sample near M(centre) with Sigma_0 = local_kernel at this zoom
  // (2009 §4.2, §6.1), from one sampler built on first use: G(x; M(c), S0) f^(x) / phi, or G(x; M(c), S0)
  // itself when no landmark projects near the view (2008 §5.1: the product would put nothing there).
  std::optional<Kernel> sigma0;
  std::optional<LocalSampler> sampler;
  auto draw = [&]() -> Eigen::VectorXd {
    if (!sigma0) {
      sigma0 = local_kernel_near(centre, zoom);
      if (near) sampler.emplace(*density_, *sigma0, constraints_);
    }
    if (sampler) return sampler->draw(rng_);
    return sample_kernel(*sigma0, constraints_, rng_, density_->options().truncation);
  };
  // The free dart (Poisson-disk test against `taken`) nearest the projection of x; none if every dart fails.
  auto dart = [&](const std::vector<Eigen::Vector2d>& taken, const Eigen::VectorXd& x) {
    const Eigen::Vector2d want = project(x).cwiseMax(inner.min).cwiseMin(inner.max);
    std::optional<Eigen::Vector2d> best;
    for (int i = 0; i < options_.darts; ++i) {
      const Eigen::Vector2d p =
          inner.min + (inner.max - inner.min).cwiseProduct(Eigen::Vector2d(uniform01(rng_), uniform01(rng_)));
      if (is_free(taken, p, side) && (!best || (p - want).squaredNorm() < (*best - want).squaredNorm()))
        best = p;
    }
    return best;
  };

  // 2008 §5.1: fewer than k landmarks project onto the view, so local samples that project into it become
  // transient landmarks; when that does not reach k (or no landmark is near), the rest go to free darts.
  if (in_view < options_.refine_threshold) {
    for (int attempt = 0; near && in_view < options_.refine_threshold && attempt < options_.refine_attempts;
         ++attempt) {
      const Eigen::VectorXd x = draw();
      const Eigen::Vector2d p = project(x);
      if (!region.contains(p)) continue;
      add_transient(x, p);
      ++in_view, ++out.refined;
    }
    std::vector<Eigen::Vector2d> taken;
    for (const MapLandmark& l : landmarks_)
      if (region.contains(l.position)) taken.push_back(l.position);
    while (in_view < options_.refine_threshold) {
      const Eigen::VectorXd x = draw();
      const std::optional<Eigen::Vector2d> p = dart(taken, x);
      if (!p) break;  // the view is full of landmarks
      add_transient(x, *p);
      taken.push_back(*p);
      ++in_view, ++out.refined;
    }
  }

  // 2008 §5.2, 2009 §4.2: landmarks first, then the session's transient landmarks in creation order, each
  // placed if it passes the Poisson-disk test (Cook 1986) against the icons placed so far.
  std::vector<Eigen::Vector2d> taken;
  auto place = [&](size_t i) {
    const MapLandmark& l = landmarks_[i];
    if (out.icons.size() >= out.target || !inner.contains(l.position) || !is_free(taken, l.position, side))
      return;
    taken.push_back(l.position);
    out.icons.push_back(
        {i, l.position, to_screen(l.position, centre, zoom, viewport), l.params, l.transient});
  };
  for (size_t i : shuffled_) place(i);
  for (size_t i = permanent_; i < landmarks_.size(); ++i) place(i);
  // Too few: new transient landmarks at Poisson-disk positions, capped at placement_rounds failed rounds.
  while (out.icons.size() < out.target && out.rounds < options_.placement_rounds) {
    const Eigen::VectorXd x = draw();
    const std::optional<Eigen::Vector2d> p = dart(taken, x);
    if (!p) {
      ++out.rounds;
      continue;
    }
    place(add_transient(x, *p));
    ++out.sampled;
  }
  return out;
}

}  // namespace procspace::kde
