#include "procspace/train/latent_navigator.hpp"

#include <fmt/format.h>

#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace::train {

Eigen::VectorXf LatentBox::clamp(const Eigen::VectorXf& z) const {
  if (z.size() != min.size())
    throw Error(fmt::format("latent point has {} coordinates, the latent box {}", z.size(), min.size()));
  return z.cwiseMax(min).cwiseMin(max);
}

bool LatentBox::contains(const Eigen::VectorXf& z) const {
  return z.size() == min.size() && (z.array() >= min.array()).all() && (z.array() <= max.array()).all();
}

void LatentBox::validate() const {
  if (min.size() == 0) throw ValidationError("latent box: no axes");
  if (min.size() != max.size())
    throw ValidationError(fmt::format("latent box: min has {} axes, max {}", min.size(), max.size()));
  for (Eigen::Index i = 0; i < min.size(); ++i) {
    if (!std::isfinite(min[i]) || !std::isfinite(max[i]))
      throw ValidationError(fmt::format("latent box: axis {} is not finite", i));
    if (min[i] > max[i])
      throw ValidationError(fmt::format("latent box: axis {} has min {} > max {}", i, min[i], max[i]));
  }
}

LatentNavigator::LatentNavigator(LatentBox box) : box_(std::move(box)) {
  box_.validate();
  current_ = box_.center();
}

void LatentNavigator::set_current(const Eigen::VectorXf& z) {
  for (Eigen::Index i = 0; i < z.size(); ++i)
    if (!std::isfinite(z[i])) throw Error(fmt::format("latent point: coordinate {} is not finite", i));
  current_ = box_.clamp(z);
}

void LatentNavigator::set_step(double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw Error(fmt::format("step size {} is outside (0, 1] (a fraction of each axis' extent)", fraction));
  step_ = fraction;
}

void LatentNavigator::check(Move move) const {
  if (move.axis < 0 || move.axis >= box_.dimensions())
    throw Error(fmt::format("latent axis {} does not exist (the box has {})", move.axis, box_.dimensions()));
  if (move.direction != 1 && move.direction != -1)
    throw Error(fmt::format("move direction must be +1 or -1, got {}", move.direction));
}

Eigen::VectorXf LatentNavigator::next(Move move) const {
  check(move);
  Eigen::VectorXf z = current_;
  const float extent = box_.max[move.axis] - box_.min[move.axis];
  z[move.axis] += static_cast<float>(move.direction * step_) * extent;
  return box_.clamp(z);
}

Eigen::VectorXf LatentNavigator::last(Move move) const {
  check(move);
  Eigen::VectorXf z = current_;
  z[move.axis] = move.direction > 0 ? box_.max[move.axis] : box_.min[move.axis];
  return z;
}

bool LatentNavigator::apply(Move move) {
  const Eigen::VectorXf z = next(move);
  const bool changed = z != current_;
  current_ = z;
  return changed;
}

}  // namespace procspace::train
