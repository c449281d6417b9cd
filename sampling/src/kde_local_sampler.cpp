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
using detail::Gaussian;
using detail::kLog2Pi;
using detail::local_product;
using detail::log_marginal;
using detail::max_eigenvalue_bound;
using detail::parallel_for;
using detail::split;
using detail::to_gaussian;

Eigen::VectorXd sample_kernel(const Kernel& kernel, const Constraints& constraints, Rng& rng,
                              const TruncatedMvnOptions& options) {
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  for (int f : fixed)
    if (f < 0 || f >= kernel.mean.size())
      throw ParamError(fmt::format("KDE: constrained index {} out of range", f));
  return draw_gaussian(to_gaussian(kernel), fixed, values, rng, options);
}

Eigen::VectorXd KernelDensity::sample_local(const Kernel& sigma0, Rng& rng,
                                            const Constraints& constraints) const {
  return LocalSampler(*this, sigma0, constraints).draw(rng);
}

namespace {

// log G(x0; x_i, S0 + S_i) of 2009 §6.1 (the constant of local_product), factoring S0 + S_i in place in
// `buffer` (d by d, reused between kernels) when either is full.
double log_local_weight(const Gaussian& g0, const Kernel& ki, Eigen::MatrixXd& buffer) {
  const auto d = g0.mean.size();
  if (g0.diagonal() && ki.diagonal()) {
    const Eigen::ArrayXd sum = g0.var.array() + ki.variances.array();
    return -0.5 * (d * kLog2Pi + sum.log().sum() + ((g0.mean - ki.mean).array().square() / sum).sum());
  }
  if (g0.diagonal()) {
    buffer = ki.covariance;
    buffer.diagonal() += g0.var;
  } else {
    buffer = g0.cov;
    if (ki.diagonal())
      buffer.diagonal() += ki.variances;
    else
      buffer += ki.covariance;
  }
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(buffer);
  if (llt.info() != Eigen::Success) throw ValidationError("KDE: Sigma0 + Sigma_i is not positive definite");
  Eigen::VectorXd y = g0.mean - ki.mean;
  llt.matrixL().solveInPlace(y);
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
  log_weights_ = Eigen::VectorXd::Constant(n, -std::numeric_limits<double>::infinity());
  const Gaussian g0 = to_gaussian(sigma0_);
  if (!constraints_.empty()) {
    // Weight G(x0; x_i, S0 + S_i) (2009 §6.1) times the product's marginal at the constraints (§6.2).
    std::vector<int> fixed;
    Eigen::VectorXd values;
    split(constraints_, fixed, values);
    parallel_for(n, density.options().threads, [&](Eigen::Index i) {
      Gaussian product;
      const double lw = local_product(g0, to_gaussian(density.kernel(static_cast<size_t>(i))), &product);
      log_weights_[i] = lw + log_marginal(product, fixed, values);
    });
    exact_ = static_cast<size_t>(n);
    return;
  }
  Eigen::MatrixXd buffer;
  if (g0.diagonal() && density.all_diagonal_) {
    for (Eigen::Index i = 0; i < n; ++i)
      log_weights_[i] = log_local_weight(g0, density.kernel(static_cast<size_t>(i)), buffer);
    exact_ = static_cast<size_t>(n);
    return;
  }
  // Upper bounds: log |S0 + S_i| >= d log(|S0|^(1/d) + |S_i|^(1/d)) (Minkowski) and
  // r^T (S0 + S_i)^-1 r >= |r|^2 / (lambda_max(S0) + lambda_max(S_i)).
  const double dd = static_cast<double>(d);
  const double lambda0 = max_eigenvalue_bound(g0);
  Eigen::VectorXd bound(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Kernel& k = density.kernel(static_cast<size_t>(i));
    const double a = sigma0_.log_det / dd, b = k.log_det / dd, m = std::max(a, b);
    const double log_det_bound = dd * (m + std::log(std::exp(a - m) + std::exp(b - m)));
    const double maha_bound =
        (sigma0_.mean - k.mean).squaredNorm() / (lambda0 + density.max_eigenvalue_[static_cast<size_t>(i)]);
    bound[i] = -0.5 * (dd * kLog2Pi + log_det_bound + maha_bound);
  }
  std::vector<Eigen::Index> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::sort(order.begin(), order.end(), [&](Eigen::Index p, Eigen::Index q) { return bound[p] > bound[q]; });
  const double margin = std::log(static_cast<double>(n) / kSkipTolerance);
  double best = -std::numeric_limits<double>::infinity();
  // Kernels in bound order, in blocks evaluated on the density's threads; a block starts only with kernels
  // whose bound is within the margin of the best exact weight so far (the first block is the top kernel).
  size_t start = 0;
  for (size_t block = 1; start < order.size(); block = 64) {
    size_t end = std::min(order.size(), start + block);
    while (end > start && bound[order[end - 1]] < best - margin) --end;  // bounds decrease along order
    if (end == start) break;
    parallel_for(static_cast<Eigen::Index>(end - start), density.options().threads, [&](Eigen::Index j) {
      thread_local Eigen::MatrixXd block_buffer;
      const Eigen::Index i = order[start + static_cast<size_t>(j)];
      log_weights_[i] = log_local_weight(g0, density.kernel(static_cast<size_t>(i)), block_buffer);
    });
    for (size_t j = start; j < end; ++j) best = std::max(best, log_weights_[order[j]]);
    exact_ += end - start;
    start = end;
  }
}

Eigen::VectorXd LocalSampler::draw(Rng& rng) const {
  const size_t chosen = sample_log_weights(log_weights_, rng);
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints_, fixed, values);
  Gaussian product;
  local_product(to_gaussian(sigma0_), to_gaussian(density_->kernel(chosen)), &product);
  return draw_gaussian(product, fixed, values, rng, density_->options().truncation);
}

}  // namespace procspace::kde
