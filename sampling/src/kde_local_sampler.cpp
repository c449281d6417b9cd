#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "kde_gaussian.hpp"
#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {

using detail::draw_gaussian;
using detail::kLog2Pi;
using detail::local_product;
using detail::log_marginal;
using detail::parallel_for;
using detail::split;

Eigen::VectorXd sample_kernel(const Kernel& kernel, const Constraints& constraints, Rng& rng,
                              const TruncatedMvnOptions& options) {
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  for (int f : fixed)
    if (f < 0 || f >= kernel.mean.size())
      throw ParamError(fmt::format("KDE: constrained index {} out of range", f));
  return draw_gaussian(kernel, fixed, values, rng, options);
}

Eigen::VectorXd KernelDensity::sample_local(const Kernel& sigma0, Rng& rng,
                                            const Constraints& constraints) const {
  return LocalSampler(*this, sigma0, constraints).draw(rng);
}

namespace {

// Relative slack on each bound against rounding in the eigenvalues and sums (bounds and weights are ~1e3).
constexpr double kBoundSlack = 1e-9;
// Eigenvectors of S0 that the Mahalanobis bound resolves (projecting r costs N d of them multiply-adds);
// the other directions share one denominator.
constexpr Eigen::Index kTopDirections = 16;

// sum_k log v_k for positive v, one log per 8 factors (a log costs ~20 multiplies); a product that leaves
// the normal range takes one log per factor.
double sum_log(const Eigen::ArrayXd& v) {
  double sum = 0.0;
  for (Eigen::Index k = 0; k < v.size(); k += 8) {
    const auto block = v.segment(k, std::min<Eigen::Index>(8, v.size() - k));
    const double p = block.prod();
    sum += std::isnormal(p) ? std::log(p) : block.log().sum();
  }
  return sum;
}

// log G(x0; x_i, S0 + S_i) of 2009 §6.1 (the constant of local_product), factoring S0 + S_i in place in
// `buffer` (d by d, reused between kernels) when either is full.
double log_local_weight(const Kernel& s0, const Kernel& ki, Eigen::MatrixXd& buffer) {
  const auto d = s0.mean.size();
  if (s0.diagonal() && ki.diagonal()) {
    const Eigen::ArrayXd sum = s0.variances.array() + ki.variances.array();
    return -0.5 * (d * kLog2Pi + sum.log().sum() + ((s0.mean - ki.mean).array().square() / sum).sum());
  }
  // Only the lower triangle is factored, so only it is summed (S_i is usually cold in memory).
  buffer.resize(d, d);
  if (s0.diagonal()) {
    buffer.triangularView<Eigen::Lower>() = ki.covariance;
    buffer.diagonal() += s0.variances;
  } else if (ki.diagonal()) {
    buffer.triangularView<Eigen::Lower>() = s0.covariance;
    buffer.diagonal() += ki.variances;
  } else {
    buffer.triangularView<Eigen::Lower>() = s0.covariance + ki.covariance;
  }
  if (!detail::cholesky_in_place(buffer))
    throw ValidationError("KDE: Sigma0 + Sigma_i is not positive definite");
  Eigen::VectorXd y = s0.mean - ki.mean;
  buffer.triangularView<Eigen::Lower>().solveInPlace(y);
  return -0.5 * (d * kLog2Pi + 2.0 * buffer.diagonal().array().log().sum() + y.squaredNorm());
}

}  // namespace

LocalSampler::LocalSampler(const KernelDensity& density, const Kernel& sigma0, const Constraints& constraints)
    : density_(&density), sigma0_(sigma0), constraints_(constraints) {
  const auto d = density.landmarks().cols();
  if (sigma0.mean.size() != d)
    throw ParamError(fmt::format("KDE: Sigma0 has {} parameters, the density {}", sigma0.mean.size(), d));
  density.validate_constraints(constraints);
  const auto n = static_cast<Eigen::Index>(density.size());
  log_weights_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  if (!constraints_.empty() || (sigma0_.diagonal() && density.all_diagonal_)) {
    // Weight G(x0; x_i, S0 + S_i) (2009 §6.1) times the product's marginal at the constraints (§6.2).
    std::vector<int> fixed;
    Eigen::VectorXd values;
    split(constraints_, fixed, values);
    if (fixed.empty()) {  // all diagonal: O(N d), cheaper than starting threads
      for (Eigen::Index i = 0; i < n; ++i)
        log_weights_[i] = log_local_weight(sigma0_, density.kernel(static_cast<size_t>(i)), buffer_);
    } else {
      parallel_for(n, density.options().threads, [&](Eigen::Index i) {
        Kernel product;
        log_weights_[i] = local_product(sigma0_, density.kernel(static_cast<size_t>(i)), &product) +
                          log_marginal(product, fixed, values);
      });
    }
    exact_ = static_cast<size_t>(n);
    log_bounds_ = log_weights_;
  } else {
    // The bounds of log_bound from the spectrum mu of S0 and r = x0 - x_i along its top kTopDirections
    // eigenvectors, y_i = V^T r: r^T (S0 + l I)^-1 r >= sum_top y_k^2 / (mu_k + l) + (|r|^2 - |y|^2) /
    // (mu_rest + l) with mu_rest the largest eigenvalue left out (the other directions get their worst
    // denominator).
    const Eigen::MatrixXd r = (-density.landmarks()).rowwise() + sigma0_.mean.transpose();
    const Eigen::Index top = std::min<Eigen::Index>(d, kTopDirections);
    Eigen::ArrayXd mu;  // increasing
    Eigen::MatrixXd y;
    if (sigma0_.diagonal()) {
      std::vector<Eigen::Index> order(static_cast<size_t>(d));
      std::iota(order.begin(), order.end(), Eigen::Index{0});
      std::sort(order.begin(), order.end(),
                [&](Eigen::Index p, Eigen::Index q) { return sigma0_.variances[p] < sigma0_.variances[q]; });
      mu = sigma0_.variances(order);
      y = r(Eigen::all, std::vector<Eigen::Index>(order.end() - top, order.end()));
    } else {
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sigma0_.covariance);
      mu = eig.eigenvalues();
      y.noalias() = r * eig.eigenvectors().rightCols(top);
    }
    const Eigen::ArrayXXd y2 = y.array().square();
    const Eigen::ArrayXd rest = (r.rowwise().squaredNorm() - y.rowwise().squaredNorm()).array().max(0.0);
    const Eigen::ArrayXd mu_top = mu.tail(top);
    const double mu_rest = top < d ? mu[d - top - 1] : 0.0;
    const Eigen::ArrayXd mu_decreasing = mu.reverse();
    const double dd = static_cast<double>(d);
    log_bounds_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Kernel& k = density.kernel(static_cast<size_t>(i));
      const Eigen::VectorXd& lambda = density.eigenvalues_[static_cast<size_t>(i)];
      const double fiedler = sum_log(mu_decreasing + lambda.array());
      const double a = sigma0_.log_det / dd, b = k.log_det / dd, m = std::max(a, b);
      const double minkowski = dd * (m + std::log(std::exp(a - m) + std::exp(b - m)));
      const double lambda_max = lambda[0] / (1.0 - detail::kEigenvalueTolerance);  // >= the largest
      const double maha =
          (y2.row(i) / (mu_top + lambda_max).transpose()).sum() + rest[i] / (mu_rest + lambda_max);
      const double u = -0.5 * (dd * kLog2Pi + std::max(fiedler, minkowski) + maha);
      log_bounds_[i] = u + kBoundSlack * (1.0 + std::abs(u));
    }
  }
  reference_ = log_bounds_.maxCoeff();
  if (!std::isfinite(reference_))
    throw ValidationError("KDE: every local kernel weight is zero or not finite");
  proposal_.resize(n);
  for (Eigen::Index i = 0; i < n; ++i)
    proposal_[i] = std::exp((std::isnan(log_weights_[i]) ? log_bounds_[i] : log_weights_[i]) - reference_);
}

double LocalSampler::log_weight(size_t i) {
  const auto k = static_cast<Eigen::Index>(i);
  if (std::isnan(log_weights_[k])) {
    log_weights_[k] = log_local_weight(sigma0_, density_->kernel(i), buffer_);
    proposal_[k] = std::exp(log_weights_[k] - reference_);
    ++exact_;
  }
  return log_weights_[k];
}

size_t LocalSampler::draw_index(Rng& rng) {
  // Rejection with the proposal q_i = w_i where known, u_i >= w_i elsewhere: each round returns i with
  // probability (q_i / Q) (w_i / q_i), proportional to w_i (2009 §6.1, Appendix B's scaling by the largest).
  for (;;) {
    double u = uniform01(rng) * proposal_.sum();
    Eigen::Index i = 0;
    while (i + 1 < proposal_.size() && (u -= proposal_[i]) > 0.0) ++i;
    const bool known = !std::isnan(log_weights_[i]);
    const double log_w = log_weight(static_cast<size_t>(i));
    if (known || std::log(uniform01(rng)) <= log_w - log_bounds_[i]) return static_cast<size_t>(i);
  }
}

Eigen::VectorXd LocalSampler::draw(Rng& rng) {
  const size_t chosen = draw_index(rng);
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints_, fixed, values);
  Kernel product;
  local_product(sigma0_, density_->kernel(chosen), &product);
  return draw_gaussian(product, fixed, values, rng, density_->options().truncation);
}

}  // namespace procspace::kde
