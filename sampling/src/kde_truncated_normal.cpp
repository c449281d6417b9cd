#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/truncated_normal.hpp"

namespace procspace::kde {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2Pi = 2.5066282746310002;

double exponential(double rate, Rng& rng) {
  return -std::log(uniform01(rng)) / rate;
}

// Robert 1995 Prop. 2.3 with a >= 0: exponential proposal translated to a, optimal rate alpha*.
double sample_tail(double a, double b, Rng& rng) {
  const double rate = 0.5 * (a + std::sqrt(a * a + 4.0));
  for (;;) {
    const double z = a + exponential(rate, rng);
    if (z > b) continue;
    const double d = z - rate;
    if (uniform01(rng) <= std::exp(-0.5 * d * d)) return z;
  }
}

// Robert 1995 §2.2: uniform proposal on [a, b]; rho(z) is the density ratio to its bound on [a, b].
double sample_uniform_proposal(double a, double b, Rng& rng) {
  for (;;) {
    const double z = a + (b - a) * uniform01(rng);
    double log_rho = -0.5 * z * z;
    if (a > 0.0) log_rho = 0.5 * (a * a - z * z);
    if (b < 0.0) log_rho = 0.5 * (b * b - z * z);
    if (std::log(uniform01(rng)) <= log_rho) return z;
  }
}

double sample_nonnegative_lower(double a, double b, Rng& rng) {
  // Uniform beats the exponential when b - a is below Robert's threshold (acceptance rates compared).
  const double root = std::sqrt(a * a + 4.0);
  const double threshold = 2.0 * std::sqrt(std::exp(1.0)) / (a + root) * std::exp(0.25 * (a * a - a * root));
  if (b < kInf && b - a < threshold) return sample_uniform_proposal(a, b, rng);
  return sample_tail(a, b, rng);
}

double normal_cdf_upper(double x) {
  return 0.5 * std::erfc(x / std::sqrt(2.0));
}
double normal_pdf(double x) {
  return std::isinf(x) ? 0.0 : std::exp(-0.5 * x * x) / kSqrt2Pi;
}

}  // namespace

double uniform01(Rng& rng) {
  return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53;
}

double standard_normal(Rng& rng) {
  for (;;) {
    const double u = 2.0 * uniform01(rng) - 1.0;
    const double v = 2.0 * uniform01(rng) - 1.0;
    const double s = u * u + v * v;
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

double sample_truncated_standard_normal(double a, double b, Rng& rng) {
  if (!(a < b)) throw ParamError(fmt::format("truncated normal: empty interval [{}, {}]", a, b));
  if (a >= 0.0) return sample_nonnegative_lower(a, b, rng);
  if (b <= 0.0) return -sample_nonnegative_lower(-b, -a, rng);
  // The interval holds the mode: uniform acceptance sqrt(2 pi) P / (b - a) vs normal acceptance P.
  if (b - a < kSqrt2Pi) return sample_uniform_proposal(a, b, rng);
  for (;;) {
    const double z = standard_normal(rng);
    if (z >= a && z <= b) return z;
  }
}

double sample_truncated_normal(double mean, double sd, double lo, double hi, Rng& rng) {
  if (!(sd > 0.0) || !std::isfinite(sd))
    throw ParamError(fmt::format("truncated normal: standard deviation {} is not positive", sd));
  if (!(lo < hi)) throw ParamError(fmt::format("truncated normal: empty interval [{}, {}]", lo, hi));
  // The clamp only absorbs rounding of mean + sd * z when the bounds are many deviations away.
  return std::clamp(mean + sd * sample_truncated_standard_normal((lo - mean) / sd, (hi - mean) / sd, rng), lo,
                    hi);
}

TruncatedMoments truncated_standard_normal_moments(double a, double b) {
  // Z = Phi(b) - Phi(a) from the upper tails on the side away from the mode, to keep far tails accurate.
  const bool flip = a + b < 0.0;
  const double lo = flip ? -b : a;
  const double hi = flip ? -a : b;
  const double z = normal_cdf_upper(lo) - normal_cdf_upper(hi);
  const double pa = normal_pdf(lo), pb = normal_pdf(hi);
  const double ta = std::isinf(lo) ? 0.0 : lo * pa, tb = std::isinf(hi) ? 0.0 : hi * pb;
  const double mean = (pa - pb) / z;
  TruncatedMoments m;
  m.mean = flip ? -mean : mean;
  m.variance = 1.0 + (ta - tb) / z - mean * mean;
  return m;
}

Eigen::VectorXd sample_truncated_diagonal_unit_box(const Eigen::VectorXd& mean,
                                                   const Eigen::VectorXd& variances, Rng& rng) {
  Eigen::VectorXd x(mean.size());
  for (Eigen::Index s = 0; s < mean.size(); ++s)
    x[s] = sample_truncated_normal(mean[s], std::sqrt(variances[s]), 0.0, 1.0, rng);
  return x;
}

Eigen::VectorXd sample_truncated_mvn_unit_box(const Eigen::VectorXd& mean, const Eigen::MatrixXd& chol_lower,
                                              Rng& rng, const TruncatedMvnOptions& options) {
  const Eigen::Index d = mean.size();
  Eigen::VectorXd z(d);
  for (int attempt = 0; attempt < options.max_rejections; ++attempt) {
    for (Eigen::Index s = 0; s < d; ++s) z[s] = standard_normal(rng);
    const Eigen::VectorXd x = mean + chol_lower.triangularView<Eigen::Lower>() * z;
    if ((x.array() >= 0.0).all() && (x.array() <= 1.0).all()) return x;
  }
  // Robert 1995 §3: Gibbs over coordinates; x_s | x_-s ~ N(mu_s - (P_s. (x - mu) - P_ss (x_s - mu_s)) / P_ss,
  // 1 / P_ss) truncated to [0, 1], with P the precision matrix.
  const Eigen::MatrixXd l_inv =
      chol_lower.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(d, d));
  const Eigen::MatrixXd precision = l_inv.transpose() * l_inv;
  Eigen::VectorXd x = mean.cwiseMax(0.0).cwiseMin(1.0);
  Eigen::VectorXd r = x - mean;
  for (int sweep = 0; sweep < options.gibbs_sweeps; ++sweep) {
    for (Eigen::Index s = 0; s < d; ++s) {
      const double p_ss = precision(s, s);
      const double cond_mean = mean[s] - (precision.row(s).dot(r) - p_ss * r[s]) / p_ss;
      x[s] = sample_truncated_normal(cond_mean, 1.0 / std::sqrt(p_ss), 0.0, 1.0, rng);
      r[s] = x[s] - mean[s];
    }
  }
  return x;
}

}  // namespace procspace::kde
