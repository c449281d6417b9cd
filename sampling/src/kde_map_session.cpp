#include "procspace/sampling/kde/map_session.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace::kde {

KdeOptions MapSession::kde_options_for(Eigen::Index landmarks) {
  KdeOptions options;
  options.diagonal = landmarks > kMaxFullBandwidthLandmarks;
  return options;
}

MapSession::MapSession(const Eigen::MatrixXd& landmarks, KdeOptions kde, MapOptions map)
    : density_(std::make_shared<const KernelDensity>(landmarks, kde)),
      map_(density_, map),
      rng_(map.seed + 1) {
  const MapRegion extent = map_.extent();
  centre_ = 0.5 * (extent.min + extent.max);  // zoom 1 fits every permanent landmark about this centre
}

std::unique_ptr<MapSession> MapSession::open(const LandmarkStore& store, const ProceduralModel& model,
                                             MapOptions map) {
  const std::vector<StoredLandmark> rows = store.list(model);
  auto session = std::make_unique<MapSession>(store.normalized(model), map);
  const std::map<int64_t, Eigen::Vector2d> layout = store.layout(model);
  for (size_t i = 0; i < rows.size(); ++i) {
    session->ids_.push_back(rows[i].id);
    if (const auto it = layout.find(rows[i].id); it != layout.end())
      session->map_.set_position(i, it->second);
  }
  const MapRegion extent = session->map_.extent();
  session->centre_ = 0.5 * (extent.min + extent.max);
  return session;
}

void MapSession::move_landmark(size_t landmark, const Eigen::Vector2d& position) {
  if (landmark >= map_.permanent_count())
    throw ParamError(
        fmt::format("map: no stored landmark {} to move (have {})", landmark, map_.permanent_count()));
  map_.set_position(landmark, position);
  last_.reset();
}

int64_t MapSession::store_id(size_t landmark) const {
  return landmark < ids_.size() ? ids_[landmark] : -1;
}

void MapSession::set_viewport(double width_px, double height_px) {
  if (!(width_px > 0.0 && height_px > 0.0))
    throw ParamError(fmt::format("map viewport {} x {} px is empty", width_px, height_px));
  viewport_ = {width_px, height_px};
}

void MapSession::set_zoom(double zoom) {
  zoom_ = std::clamp(zoom, kMinZoom, kMaxZoom);
}

void MapSession::set_view(const Eigen::Vector2d& centre, double zoom) {
  centre_ = centre;
  set_zoom(zoom);
}

void MapSession::zoom_at(double factor, const Eigen::Vector2d& px) {
  const Eigen::Vector2d anchor = to_map(px);
  set_zoom(zoom_ * factor);
  centre_ += anchor - to_map(px);  // the anchor stays under the cursor
}

void MapSession::pan(const Eigen::Vector2d& delta_px) {
  const Eigen::Vector2d origin(0.5 * viewport_.width_px, 0.5 * viewport_.height_px);
  centre_ += to_map(origin) - to_map(origin + delta_px);
}

Eigen::Vector2d MapSession::to_map(const Eigen::Vector2d& px) const {
  return map_.from_screen(px, centre_, zoom_, viewport_);
}

Eigen::Vector2d MapSession::to_screen(const Eigen::Vector2d& y) const {
  return map_.to_screen(y, centre_, zoom_, viewport_);
}

Eigen::VectorXd MapSession::params_at(const Eigen::Vector2d& px) const {
  Eigen::VectorXd x = map_.manifold(to_map(px));
  for (const Constraint& c : map_.constraints()) x[static_cast<Eigen::Index>(c.index)] = c.value;
  return x.cwiseMax(0.0).cwiseMin(1.0);
}

bool MapSession::satisfies(const Eigen::VectorXd& params, double tolerance) const {
  for (const Constraint& c : map_.constraints())
    if (std::abs(params[static_cast<Eigen::Index>(c.index)] - c.value) > tolerance) return false;
  return true;
}

MapSession::ViewKey MapSession::view_key() const {
  return {centre_.x(),        centre_.y(),         zoom_,
          viewport_.width_px, viewport_.height_px, static_cast<double>(map_.landmarks().size())};
}

MapRefresh MapSession::refresh() {
  if (last_ && last_->first == view_key()) return last_->second;
  MapRefresh r = map_.refresh(centre_, zoom_, viewport_);
  for (MapIcon& icon : r.icons) {
    if (satisfies(icon.params)) continue;
    auto it = conditioned_.find(icon.landmark);
    if (it == conditioned_.end()) {
      // Sigma_0 around the landmark with the constrained values, then x ~ G(x; x0, Sigma0) f^(x) | x_2
      // (2009 §6.1, §6.2).
      Eigen::VectorXd x0 = icon.params;
      for (const Constraint& c : map_.constraints()) x0[static_cast<Eigen::Index>(c.index)] = c.value;
      const Kernel sigma0 = map_.local_kernel(x0, zoom_);
      it =
          conditioned_.emplace(icon.landmark, density_->sample_local(sigma0, rng_, map_.constraints())).first;
    }
    icon.params = it->second;
  }
  last_.emplace(view_key(), r);
  return r;
}

void MapSession::set_constraints(Constraints constraints) {
  for (const Constraint& c : constraints)
    if (c.index >= dimensions())
      throw ParamError(fmt::format("constraint on parameter {}: the model has {}", c.index, dimensions()));
  map_.set_constraints(std::move(constraints));
  conditioned_.clear();
  last_.reset();
}

size_t MapSession::add_landmark(const Eigen::VectorXd& params) {
  return map_.add_transient(params);
}

}  // namespace procspace::kde
