// Navigation state of the latent space (Yumer et al. 2015, "Navigation"): the current point z inside the
// latent box, the step size, and the "next" (one step) and "last" (box edge) models along each arrow.
#pragma once
#include <Eigen/Core>

namespace procspace::train {

struct LatentBox {
  Eigen::VectorXf min;  // per latent axis
  Eigen::VectorXf max;

  int dimensions() const { return static_cast<int>(min.size()); }
  Eigen::VectorXf center() const { return 0.5f * (min + max); }
  Eigen::VectorXf clamp(const Eigen::VectorXf& z) const;  // throws Error on a dimension mismatch
  bool contains(const Eigen::VectorXf& z) const;
  void validate() const;  // throws ValidationError: sizes differ, empty, NaN, min > max
};

// An arrow: one latent axis and a direction (+1 or -1).
struct Move {
  int axis = 0;
  int direction = 1;
};

class LatentNavigator {
 public:
  // The step is a fraction of each axis' extent (max - min), in (0, 1].
  static constexpr double kDefaultStep = 0.1;

  explicit LatentNavigator(LatentBox box);  // starts at the box centre; throws ValidationError

  const LatentBox& box() const { return box_; }
  const Eigen::VectorXf& current() const { return current_; }
  double step() const { return step_; }
  void set_current(const Eigen::VectorXf& z);  // clamped to the box; throws Error on a dimension mismatch
  void set_step(double fraction);              // throws Error outside (0, 1]

  // z moved one step along the arrow, clamped to the box.
  Eigen::VectorXf next(Move move) const;
  // z moved to the box edge along the arrow (the farthest model in that direction).
  Eigen::VectorXf last(Move move) const;
  // current = next(move); returns whether the point changed (false at the box edge).
  bool apply(Move move);

 private:
  void check(Move move) const;
  LatentBox box_;
  Eigen::VectorXf current_;
  double step_ = kDefaultStep;
};

}  // namespace procspace::train
