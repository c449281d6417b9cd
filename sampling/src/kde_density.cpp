#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <nanoflann.hpp>
#include <numbers>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kZeroDistanceSq = 1e-24;

// A Gaussian in covariance form, diagonal (var) or full (cov), used while sampling.
struct Gaussian {
  Eigen::VectorXd mean;
  Eigen::VectorXd var;  // diagonal case
  Eigen::MatrixXd cov;  // full case; empty when diagonal
  bool diagonal() const { return cov.size() == 0; }
};

Gaussian to_gaussian(const Kernel& k) {
  return {k.mean, k.variances, k.covariance};
}

Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& m) {
  return 0.5 * (m + m.transpose());
}

// Cholesky of a covariance that should be positive definite but may have lost it to rounding: adds a growing
// multiple of the identity (relative to the mean diagonal) until the factorization succeeds.
Eigen::MatrixXd robust_cholesky(const Eigen::MatrixXd& cov) {
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  const double scale = std::max(cov.diagonal().mean(), std::numeric_limits<double>::min());
  const auto n = cov.rows();
  for (double jitter = 1e-12; jitter <= 1.0; jitter *= 10.0) {
    llt.compute(cov + jitter * scale * Eigen::MatrixXd::Identity(n, n));
    if (llt.info() == Eigen::Success) return llt.matrixL();
  }
  throw ValidationError("KDE: covariance is not positive definite even after regularization");
}

// log G(x; mean, Sigma) restricted to the given coordinates (2009 Appendix B).
double log_marginal(const Gaussian& g, const std::vector<int>& idx, const Eigen::VectorXd& values) {
  const auto m = static_cast<Eigen::Index>(idx.size());
  const Eigen::VectorXd r = values - g.mean(idx);
  if (g.diagonal()) {
    const Eigen::VectorXd v = g.var(idx);
    return -0.5 * (m * kLog2Pi + v.array().log().sum() + (r.array().square() / v.array()).sum());
  }
  const Eigen::MatrixXd l = robust_cholesky(g.cov(idx, idx));
  const Eigen::VectorXd y = l.triangularView<Eigen::Lower>().solve(r);
  return -0.5 * (m * kLog2Pi + 2.0 * l.diagonal().array().log().sum() + y.squaredNorm());
}

// Draws x ~ g conditioned on x_F = values (2009 §6.2), the free coordinates truncated to [0,1].
Eigen::VectorXd draw(const Gaussian& g, const std::vector<int>& fixed, const Eigen::VectorXd& values,
                     Rng& rng, const TruncatedMvnOptions& options) {
  const auto d = g.mean.size();
  std::vector<int> free;
  Eigen::Array<bool, Eigen::Dynamic, 1> is_fixed = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(d, false);
  for (int f : fixed) is_fixed[f] = true;
  for (int s = 0; s < d; ++s)
    if (!is_fixed[s]) free.push_back(s);
  Eigen::VectorXd x(d);
  x(fixed) = values;
  if (free.empty()) return x;
  if (g.diagonal()) {
    x(free) = sample_truncated_diagonal_unit_box(g.mean(free), g.var(free), rng);
    return x;
  }
  Eigen::VectorXd mean = g.mean(free);
  Eigen::MatrixXd cov = g.cov(free, free);
  if (!fixed.empty()) {
    // x_1|2 = x_1 + S_12 S_22^-1 (x_2 - mu_2), S_1|2 = S_11 - S_12 S_22^-1 S_21 (2009 §6.2).
    const Eigen::MatrixXd s12 = g.cov(free, fixed);
    const Eigen::LLT<Eigen::MatrixXd> s22(g.cov(fixed, fixed));
    mean += s12 * s22.solve(values - g.mean(fixed));
    cov = symmetrized(cov - s12 * s22.solve(s12.transpose()));
  }
  x(free) = sample_truncated_mvn_unit_box(mean, robust_cholesky(cov), rng, options);
  return x;
}

// The i-th summand of 2009 §6.1: G(x0; x_i, S0 + S_i) G(x; x'_i, S'_i); returns log of the constant.
double local_product(const Gaussian& g0, const Gaussian& gi, Gaussian* product) {
  const auto d = g0.mean.size();
  const Eigen::VectorXd r = g0.mean - gi.mean;
  if (g0.diagonal() && gi.diagonal()) {
    const Eigen::ArrayXd s = g0.var.array() + gi.var.array();
    if (product) {
      product->var = g0.var.array() * gi.var.array() / s;  // (S0^-1 + Si^-1)^-1
      product->mean = gi.mean.array() + gi.var.array() * r.array() / s;
      product->cov.resize(0, 0);
    }
    return -0.5 * (d * kLog2Pi + s.log().sum() + (r.array().square() / s).sum());
  }
  const Eigen::MatrixXd s0 = g0.diagonal() ? Eigen::MatrixXd(g0.var.asDiagonal()) : g0.cov;
  const Eigen::MatrixXd si = gi.diagonal() ? Eigen::MatrixXd(gi.var.asDiagonal()) : gi.cov;
  const Eigen::LLT<Eigen::MatrixXd> llt(s0 + si);
  if (llt.info() != Eigen::Success) throw ValidationError("KDE: Sigma0 + Sigma_i is not positive definite");
  const Eigen::MatrixXd l = llt.matrixL();
  const Eigen::VectorXd y = l.triangularView<Eigen::Lower>().solve(r);
  if (product) {
    // x'_i = x_i + S_i (S0 + S_i)^-1 (x0 - x_i); S'_i = S - S (S0 + S_i)^-1 S with S the smaller of the two,
    // which equals (S0^-1 + S_i^-1)^-1 and avoids cancellation.
    product->mean = gi.mean + si * llt.solve(r);
    const Eigen::MatrixXd& small = s0.trace() < si.trace() ? s0 : si;
    const Eigen::MatrixXd w = l.triangularView<Eigen::Lower>().solve(small);
    product->cov = symmetrized(small - w.transpose() * w);
    product->var = product->cov.diagonal();
  }
  return -0.5 * (d * kLog2Pi + 2.0 * l.diagonal().array().log().sum() + y.squaredNorm());
}

}  // namespace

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

ShrunkCovariance shrunk_weighted_covariance(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                            const Eigen::VectorXd& weights, bool diagonal_only) {
  const Eigen::MatrixXd dev = points.rowwise() - centre.transpose();
  ShrunkCovariance out;
  if (diagonal_only) {
    // Sigma_ss = sum_i omega_i (x_is - x_s)^2; lambda = 1 keeps only the diagonal (Appendix A).
    const Eigen::VectorXd var =
        (dev.array().square().colwise() * weights.array()).colwise().sum().transpose();
    out.sigma = var.asDiagonal();
    out.lambda = 1.0;
    return out;
  }
  // Sigma_st = sum_i omega_i [(x_i)_s - x_s][(x_i)_t - x_t] (2009 §5.1).
  const Eigen::MatrixXd weighted = dev.array().colwise() * weights.array();
  const Eigen::MatrixXd sigma = symmetrized(dev.transpose() * weighted);
  // Gatz-Smith variance of each weighted mean (Appendix A), expanded with sum omega = 1 and N omega_bar = 1:
  // Var(Sigma_st) = N/(N-1) sum_i omega_i^2 (w_ist - Sigma_st)^2 = N/(N-1) (A - 2 Sigma B + Sigma^2 C).
  const auto n_used = (weights.array() > 0.0).count();
  double lambda = 1.0;
  if (n_used >= 2) {
    const Eigen::MatrixXd q = dev.array().square().colwise() * weights.array();
    const Eigen::MatrixXd a = q.transpose() * q;
    const Eigen::MatrixXd b = weighted.transpose() * weighted;
    const double c = weights.squaredNorm();
    const double factor = static_cast<double>(n_used) / static_cast<double>(n_used - 1);
    const Eigen::ArrayXXd var =
        (factor * (a.array() - 2.0 * sigma.array() * b.array() + sigma.array().square() * c)).max(0.0);
    const double num = var.sum() - var.matrix().diagonal().sum();
    const double den = sigma.array().square().sum() - sigma.diagonal().array().square().sum();
    lambda = den > 0.0 ? std::clamp(num / den, 0.0, 1.0) : 1.0;  // clamped, as Appendix A says
  }
  // Sigma* = lambda Phi + (1 - lambda) Sigma with Phi = diag(Sigma) (2009 §5.2).
  out.sigma = (1.0 - lambda) * sigma;
  out.sigma.diagonal() = sigma.diagonal();
  out.lambda = lambda;
  return out;
}

Eigen::VectorXd neighbourhood_weights(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                      double alpha, double kth_distance) {
  const Eigen::VectorXd dist_sq = (points.rowwise() - centre.transpose()).rowwise().squaredNorm();
  const double h = alpha * kth_distance * kth_distance;  // G(.; x, alpha ||x - x_d(k)||^2 I) (2009 §5.1)
  if (!(h > 0.0) || (dist_sq.array() > kZeroDistanceSq).count() == 0) return {};
  Eigen::VectorXd log_w = -0.5 * dist_sq / h;
  for (Eigen::Index i = 0; i < log_w.size(); ++i)
    if (dist_sq[i] <= kZeroDistanceSq) log_w[i] = -std::numeric_limits<double>::infinity();
  const double m = log_w.maxCoeff();
  Eigen::VectorXd w = (log_w.array() - m).exp();
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (dist_sq[i] <= kZeroDistanceSq) w[i] = 0.0;  // vectorized exp(-inf) may leave a denormal
  return w / w.sum();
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
  Kernel k;
  k.mean = mean;
  k.covariance = symmetrized(covariance);
  k.covariance.diagonal().array() += min_variance;
  const Eigen::LLT<Eigen::MatrixXd> llt(k.covariance);
  if (llt.info() != Eigen::Success)
    throw ValidationError(fmt::format(
        "KDE: bandwidth matrix of the kernel at dimension {} is not positive definite", mean.size()));
  k.chol = llt.matrixL();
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
    return;
  }
  const int k = options_.k > 0 ? options_.k : static_cast<int>(d);  // k = n (dimension) in the paper
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd x = landmarks_.row(i).transpose();
    const Eigen::VectorXd w =
        neighbourhood_weights(landmarks_, x, options_.alpha, kth_neighbour_distance(x, k));
    if (w.size() == 0) {
      kernels_.push_back(make_diagonal_kernel(x, Eigen::VectorXd::Zero(d), options_.min_variance));
      continue;
    }
    const ShrunkCovariance s = shrunk_weighted_covariance(landmarks_, x, w, options_.diagonal);
    Kernel kernel = options_.diagonal ? make_diagonal_kernel(x, s.sigma.diagonal(), options_.min_variance)
                                      : make_kernel(x, s.sigma, options_.min_variance);
    kernel.lambda = s.lambda;
    kernels_.push_back(std::move(kernel));
  }
}

KernelDensity::~KernelDensity() = default;

KernelDensity::KernelDensity(const KernelDensity& other)
    : landmarks_(other.landmarks_),
      options_(other.options_),
      kernels_(other.kernels_),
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

namespace {
void split(const Constraints& constraints, std::vector<int>& idx, Eigen::VectorXd& values) {
  idx.clear();
  values.resize(static_cast<Eigen::Index>(constraints.size()));
  for (size_t j = 0; j < constraints.size(); ++j) {
    idx.push_back(static_cast<int>(constraints[j].index));
    values[static_cast<Eigen::Index>(j)] = constraints[j].value;
  }
}
}  // namespace

Eigen::VectorXd sample_kernel(const Kernel& kernel, const Constraints& constraints, Rng& rng,
                              const TruncatedMvnOptions& options) {
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  for (int f : fixed)
    if (f < 0 || f >= kernel.mean.size())
      throw ParamError(fmt::format("KDE: constrained index {} out of range", f));
  return draw(to_gaussian(kernel), fixed, values, rng, options);
}

Eigen::VectorXd KernelDensity::sample(Rng& rng) const {
  const auto i =
      std::min(kernels_.size() - 1, static_cast<size_t>(uniform01(rng) * static_cast<double>(size())));
  return draw(to_gaussian(kernels_[i]), {}, Eigen::VectorXd(), rng, options_.truncation);
}

Eigen::VectorXd KernelDensity::sample_local(const Kernel& sigma0, Rng& rng,
                                            const Constraints& constraints) const {
  if (sigma0.mean.size() != landmarks_.cols())
    throw ParamError(fmt::format("KDE: Sigma0 has {} parameters, the density {}", sigma0.mean.size(), dim()));
  validate_constraints(constraints);
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  const Gaussian g0 = to_gaussian(sigma0);
  Eigen::VectorXd log_w(static_cast<Eigen::Index>(size()));
  std::vector<Gaussian> products;
  if (!constraints.empty()) products.resize(kernels_.size());
  for (size_t i = 0; i < size(); ++i) {
    // Weight G(x0; x_i, S0 + S_i) (2009 §6.1), times the product's marginal at the constraints (§6.2).
    Gaussian* product = constraints.empty() ? nullptr : &products[i];
    double lw = local_product(g0, to_gaussian(kernels_[i]), product);
    if (product) lw += log_marginal(*product, fixed, values);
    log_w[static_cast<Eigen::Index>(i)] = lw;
  }
  const size_t chosen = sample_log_weights(log_w, rng);
  Gaussian product;
  if (constraints.empty()) {
    local_product(g0, to_gaussian(kernels_[chosen]), &product);
  } else {
    product = std::move(products[chosen]);
  }
  return draw(product, fixed, values, rng, options_.truncation);
}

Eigen::VectorXd KernelDensity::sample_constrained(const Constraints& constraints, Rng& rng) const {
  validate_constraints(constraints);
  if (constraints.empty()) return sample(rng);
  std::vector<int> fixed;
  Eigen::VectorXd values;
  split(constraints, fixed, values);
  Eigen::VectorXd log_w(static_cast<Eigen::Index>(size()));
  for (size_t i = 0; i < size(); ++i)
    log_w[static_cast<Eigen::Index>(i)] = log_marginal(to_gaussian(kernels_[i]), fixed, values);
  const size_t chosen = sample_log_weights(log_w, rng);
  return draw(to_gaussian(kernels_[chosen]), fixed, values, rng, options_.truncation);
}

}  // namespace procspace::kde
