#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <utility>
#include <vector>

#include "kde_gaussian.hpp"
#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {

using detail::draw_gaussian;
using detail::kLog2Pi;
using detail::kZeroDistanceSq;
using detail::log_marginal;
using detail::parallel_for;
using detail::split;
using detail::symmetrized;
using detail::weights_from_distances;

double log_sum_exp(const Eigen::VectorXd& log_values) {
  if (log_values.size() == 0) return -std::numeric_limits<double>::infinity();
  const double m = log_values.maxCoeff();
  if (!std::isfinite(m)) return m;
  return m + std::log((log_values.array() - m).exp().sum());  // 2009 Appendix B
}

size_t sample_log_weights(const Eigen::VectorXd& log_weights, Rng& rng) {
  if (log_weights.size() == 0) throw ValidationError("KDE: no weights to sample from");
  const double m = log_weights.maxCoeff();
  if (!std::isfinite(m)) throw ValidationError("KDE: every kernel weight is zero or not finite");
  const Eigen::ArrayXd w = (log_weights.array() - m).exp();  // the largest weight becomes exactly 1
  double u = uniform01(rng) * w.sum();
  for (Eigen::Index i = 0; i < w.size(); ++i) {
    u -= w[i];
    if (u <= 0.0) return static_cast<size_t>(i);
  }
  Eigen::Index last = 0;
  w.maxCoeff(&last);
  return static_cast<size_t>(last);
}

Eigen::MatrixXd Kernel::full_covariance() const {
  return diagonal() ? Eigen::MatrixXd(variances.asDiagonal()) : covariance;
}

double Kernel::log_pdf(const Eigen::VectorXd& x) const {
  const auto d = static_cast<double>(mean.size());
  const Eigen::VectorXd r = x - mean;
  double maha = 0.0;
  if (diagonal()) {
    maha = (r.array().square() / variances.array()).sum();
  } else {
    maha = chol.triangularView<Eigen::Lower>().solve(r).squaredNorm();
  }
  return -0.5 * (d * kLog2Pi + log_det + maha);  // L(x; mean, Sigma) (2009 Appendix B)
}

Kernel make_kernel(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance, double min_variance) {
  return detail::make_symmetric_kernel(mean, symmetrized(covariance), min_variance);
}

Kernel detail::make_symmetric_kernel(const Eigen::VectorXd& mean, Eigen::MatrixXd covariance,
                                     double min_variance) {
  Kernel k;
  k.mean = mean;
  k.covariance = std::move(covariance);
  k.covariance.diagonal().array() += min_variance;
  k.chol = k.covariance;
  if (!detail::cholesky_in_place(k.chol))
    throw ValidationError(fmt::format(
        "KDE: bandwidth matrix of the kernel at dimension {} is not positive definite", mean.size()));
  k.chol.triangularView<Eigen::StrictlyUpper>().setZero();
  k.variances = k.covariance.diagonal();
  k.log_det = 2.0 * k.chol.diagonal().array().log().sum();  // log |Sigma| = 2 sum log L_ss (Appendix B)
  return k;
}

Kernel make_diagonal_kernel(const Eigen::VectorXd& mean, const Eigen::VectorXd& variances,
                            double min_variance) {
  Kernel k;
  k.mean = mean;
  k.variances = variances.array() + min_variance;
  if ((k.variances.array() <= 0.0).any() || !k.variances.allFinite())
    throw ValidationError("KDE: a diagonal bandwidth is not positive");
  k.log_det = k.variances.array().log().sum();
  return k;
}

struct KernelDensity::Index {
  using Tree = nanoflann::KDTreeEigenMatrixAdaptor<Eigen::MatrixXd>;
  Eigen::MatrixXd points;
  Tree tree;
  explicit Index(const Eigen::MatrixXd& p)
      : points(p), tree(static_cast<Tree::Dimension>(p.cols()), std::cref(points), 16) {}
};

KernelDensity::KernelDensity(Eigen::MatrixXd landmarks, KdeOptions options)
    : landmarks_(std::move(landmarks)), options_(options) {
  const auto n = landmarks_.rows();
  const auto d = landmarks_.cols();
  if (n == 0 || d == 0) throw ParamError("KDE: need at least one landmark with at least one parameter");
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index s = 0; s < d; ++s)
      if (!(landmarks_(i, s) >= 0.0 && landmarks_(i, s) <= 1.0))
        throw ParamError(fmt::format("KDE: landmark {} has normalized parameter {} = {}, outside [0,1]", i, s,
                                     landmarks_(i, s)));
  if (!(options_.min_variance > 0.0)) throw ParamError("KDE: min_variance must be positive");
  index_ = std::make_unique<Index>(landmarks_);
  kernels_.reserve(static_cast<size_t>(n));
  if (options_.bandwidth == Bandwidth::kFixed) {
    // Sigma_kk = c/N sum_i ((x_i)_k - mean_k)^2 (2008 §4).
    const double c = options_.c > 0.0
                         ? options_.c
                         : std::pow(4.0 / ((static_cast<double>(d) + 2.0) * static_cast<double>(n)),
                                    2.0 / (static_cast<double>(d) + 4.0));
    const Eigen::RowVectorXd mean = landmarks_.colwise().mean();
    const Eigen::VectorXd var = (landmarks_.rowwise() - mean).array().square().colwise().mean().transpose();
    for (Eigen::Index i = 0; i < n; ++i)
      kernels_.push_back(make_diagonal_kernel(landmarks_.row(i).transpose(), c * var, options_.min_variance));
  } else {
    build_adaptive_kernels();
  }
  eigenvalues_.resize(kernels_.size());
  parallel_for(n, options_.threads, [&](Eigen::Index i) {
    eigenvalues_[static_cast<size_t>(i)] = detail::decreasing_eigenvalues(kernels_[static_cast<size_t>(i)]);
  });
  for (const Kernel& k : kernels_) all_diagonal_ = all_diagonal_ && k.diagonal();
}

void KernelDensity::build_adaptive_kernels() {
  const auto n = landmarks_.rows();
  const auto d = landmarks_.cols();
  const int k = options_.k > 0 ? options_.k : static_cast<int>(d);  // k = n (dimension) in the paper
  kernels_.resize(static_cast<size_t>(n));
  // Kernels are independent: each thread builds whole kernels, so the result does not depend on threads.
  parallel_for(n, options_.threads, [&](Eigen::Index i) {
    const Eigen::VectorXd x = landmarks_.row(i).transpose();
    // The distances serve both the k-th neighbour x_d(k) (the k-th smallest non-zero one, or the largest if
    // fewer, as kth_neighbour_distance) and the weights: one O(N d) pass instead of a k-d tree query in
    // high dimension, where the tree visits nearly every point anyway.
    const Eigen::VectorXd dist_sq = detail::squared_distances(landmarks_, x);
    std::vector<double> nonzero;
    nonzero.reserve(static_cast<size_t>(n));
    for (Eigen::Index j = 0; j < n; ++j)
      if (dist_sq[j] > kZeroDistanceSq) nonzero.push_back(dist_sq[j]);
    double kth = 0.0;
    if (!nonzero.empty()) {
      const auto nth = nonzero.begin() + static_cast<std::ptrdiff_t>(std::min(nonzero.size(), size_t(k)) - 1);
      std::nth_element(nonzero.begin(), nth, nonzero.end());
      kth = std::sqrt(*nth);
    }
    const Eigen::VectorXd w = weights_from_distances(dist_sq, options_.alpha, kth);
    Kernel& kernel = kernels_[static_cast<size_t>(i)];
    if (w.size() == 0) {
      kernel = make_diagonal_kernel(x, Eigen::VectorXd::Zero(d), options_.min_variance);
      return;
    }
    ShrunkCovariance s = shrunk_weighted_covariance(landmarks_, x, w, options_.diagonal);
    // Sigma* is exactly symmetric (its upper triangle is a copy), so it needs no symmetrizing pass.
    kernel = options_.diagonal ? make_diagonal_kernel(x, s.sigma.diagonal(), options_.min_variance)
                               : detail::make_symmetric_kernel(x, std::move(s.sigma), options_.min_variance);
    kernel.lambda = s.lambda;
  });
}

KernelDensity::~KernelDensity() = default;

KernelDensity::KernelDensity(const KernelDensity& other)
    : landmarks_(other.landmarks_),
      options_(other.options_),
      kernels_(other.kernels_),
      eigenvalues_(other.eigenvalues_),
      all_diagonal_(other.all_diagonal_),
      index_(std::make_unique<Index>(landmarks_)) {}

double KernelDensity::kth_neighbour_distance(const Eigen::VectorXd& x, int k) const {
  k = std::max(k, 1);
  const auto n = static_cast<size_t>(std::max<Eigen::Index>(landmarks_.rows(), 1));
  size_t m = std::min(n, static_cast<size_t>(k) + 1);
  std::vector<Eigen::Index> idx;
  std::vector<double> dist_sq;
  for (;;) {
    idx.assign(m, 0);
    dist_sq.assign(m, 0.0);
    index_->tree.query(x.data(), m, idx.data(), dist_sq.data());
    std::vector<double> nonzero;
    for (double d2 : dist_sq)
      if (d2 > kZeroDistanceSq) nonzero.push_back(d2);
    if (nonzero.size() >= static_cast<size_t>(k)) return std::sqrt(nonzero[static_cast<size_t>(k) - 1]);
    if (m == n) return nonzero.empty() ? 0.0 : std::sqrt(nonzero.back());  // fewer than k others: farthest
    m = std::min(n, 2 * m);
  }
}

double KernelDensity::log_density(const Eigen::VectorXd& x) const {
  if (x.size() != landmarks_.cols())
    throw ParamError(
        fmt::format("KDE: point has {} parameters, the density {}", x.size(), landmarks_.cols()));
  Eigen::VectorXd l(static_cast<Eigen::Index>(kernels_.size()));
  for (size_t i = 0; i < kernels_.size(); ++i) l[static_cast<Eigen::Index>(i)] = kernels_[i].log_pdf(x);
  return log_sum_exp(l) - std::log(static_cast<double>(kernels_.size()));
}

double KernelDensity::mean_log_likelihood(const Eigen::MatrixXd& points) const {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < points.rows(); ++i) sum += log_density(points.row(i).transpose());
  return points.rows() > 0 ? sum / static_cast<double>(points.rows()) : 0.0;
}

Kernel KernelDensity::local_kernel(const Eigen::VectorXd& x0, double alpha, int k) const {
  const auto d = landmarks_.cols();
  if (x0.size() != d)
    throw ParamError(fmt::format("KDE: x0 has {} parameters, the density {}", x0.size(), d));
  if (!(alpha > 0.0)) throw ParamError(fmt::format("KDE: local alpha must be positive, got {}", alpha));
  const int kk = k > 0 ? k : static_cast<int>(10 * d);  // "k an order of magnitude larger than n" (2009 §6.1)
  const Eigen::VectorXd w = neighbourhood_weights(landmarks_, x0, alpha, kth_neighbour_distance(x0, kk));
  if (w.size() == 0) return make_diagonal_kernel(x0, Eigen::VectorXd::Zero(d), options_.min_variance);
  const ShrunkCovariance s = shrunk_weighted_covariance(landmarks_, x0, w, options_.diagonal);
  Kernel kernel = options_.diagonal ? make_diagonal_kernel(x0, s.sigma.diagonal(), options_.min_variance)
                                    : make_kernel(x0, s.sigma, options_.min_variance);
  kernel.lambda = s.lambda;
  return kernel;
}

void KernelDensity::validate_constraints(const Constraints& constraints) const {
  Eigen::Array<bool, Eigen::Dynamic, 1> seen =
      Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(landmarks_.cols(), false);
  for (const Constraint& c : constraints) {
    if (c.index >= dim())
      throw ParamError(
          fmt::format("KDE: constrained parameter index {} out of range (d = {})", c.index, dim()));
    const auto s = static_cast<Eigen::Index>(c.index);
    if (seen[s]) throw ParamError(fmt::format("KDE: parameter {} constrained twice", c.index));
    if (!(c.value >= 0.0 && c.value <= 1.0))
      throw ParamError(fmt::format("KDE: constrained parameter {} = {} is outside [0,1]", c.index, c.value));
    seen[s] = true;
  }
}

Eigen::VectorXd KernelDensity::sample(Rng& rng) const {
  const auto i =
      std::min(kernels_.size() - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(size())));
  return draw_gaussian(kernels_[i], {}, Eigen::VectorXd(), rng, options_.truncation);
}

Eigen::VectorXd KernelDensity::sample_constrained(const Constraints& constraints, Rng& rng) const {
  validate_constraints(constraints);
  if (constraints.empty()) return sample(rng);
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  Eigen::VectorXd log_w(static_cast<Eigen::Index>(size()));
  for (size_t i = 0; i < size(); ++i)
    log_w[static_cast<Eigen::Index>(i)] = log_marginal(kernels_[i], fixed, values);
  const size_t chosen = sample_log_weights(log_w, rng);
  return draw_gaussian(kernels_[chosen], fixed, values, rng, options_.truncation);
}

}  // namespace procspace::kde
