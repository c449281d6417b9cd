#include <immintrin.h>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kde_gaussian.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {
namespace detail {

Eigen::VectorXd weights_from_distances(const Eigen::VectorXd& dist_sq, double alpha, double kth_distance) {
  const double h = alpha * kth_distance * kth_distance;  // G(.; x, alpha ||x - x_d(k)||^2 I) (2009 §5.1)
  if (!(h > 0.0) || (dist_sq.array() > detail::kZeroDistanceSq).count() == 0) return {};
  Eigen::VectorXd log_w = -0.5 * dist_sq / h;
  for (Eigen::Index i = 0; i < log_w.size(); ++i)
    if (dist_sq[i] <= detail::kZeroDistanceSq) log_w[i] = -std::numeric_limits<double>::infinity();
  const double m = log_w.maxCoeff();
  Eigen::VectorXd w = (log_w.array() - m).exp();
  for (Eigen::Index i = 0; i < w.size(); ++i)
    if (dist_sq[i] <= detail::kZeroDistanceSq) w[i] = 0.0;  // vectorized exp(-inf) may leave a denormal
  return w / w.sum();
}

}  // namespace detail

namespace {
constexpr double kNegligibleWeight = 1e-18;  // relative to the largest neighbourhood weight

// Lower triangle of A^T A for column-major A (n by d) with AVX2 and FMA: 4 x 2 blocks of dot products over
// the rows, 4 rows per instruction. About 2.5x Eigen's SSE2 rank update here (docs/BENCHMARKS.md).
__attribute__((target("avx2,fma"))) void gram_lower_avx2(const double* a, long n, long d, double* c) {
  const long n4 = n - n % 4;
  for (long s = 0; s < d; s += 4) {
    const long sw = std::min(4L, d - s);
    for (long t = 0; t < s + sw; t += 2) {
      const long tw = std::min(2L, d - t);
      // Columns past the edge repeat the last one; their sums are not stored.
      const double* as[4] = {a + s * n, a + (s + std::min(1L, sw - 1)) * n,
                             a + (s + std::min(2L, sw - 1)) * n, a + (s + std::min(3L, sw - 1)) * n};
      const double* at[2] = {a + t * n, a + (t + std::min(1L, tw - 1)) * n};
      __m256d acc[8];
      for (__m256d& v : acc) v = _mm256_setzero_pd();
      for (long k = 0; k < n4; k += 4) {
        const __m256d t0 = _mm256_loadu_pd(at[0] + k), t1 = _mm256_loadu_pd(at[1] + k);
#pragma GCC unroll 4
        for (int p = 0; p < 4; ++p) {
          const __m256d x = _mm256_loadu_pd(as[p] + k);
          acc[2 * p] = _mm256_fmadd_pd(x, t0, acc[2 * p]);
          acc[2 * p + 1] = _mm256_fmadd_pd(x, t1, acc[2 * p + 1]);
        }
      }
      alignas(32) double out[8][4];
      for (int j = 0; j < 8; ++j) _mm256_store_pd(out[j], acc[j]);
      for (long p = 0; p < sw; ++p)
        for (long q = 0; q < tw && t + q <= s + p; ++q) {
          const double* o = out[2 * p + q];
          double sum = (o[0] + o[1]) + (o[2] + o[3]);
          for (long k = n4; k < n; ++k) sum += as[p][k] * at[q][k];
          c[(t + q) * d + s + p] = sum;
        }
    }
  }
}

// The same with AVX-512: 6 x 4 blocks of dot products, 8 rows per instruction (24 accumulators). About
// 2.4x the AVX2 kernel at N = 2000, d = 100 (docs/BENCHMARKS.md).
__attribute__((target("avx512f,avx512dq,fma"))) void gram_lower_avx512(const double* a, long n, long d,
                                                                       double* c) {
  constexpr long kRows = 6;
  const long n8 = n - n % 8;
  for (long s = 0; s < d; s += kRows) {
    const long sw = std::min(kRows, d - s);
    for (long t = 0; t < s + sw; t += 4) {
      const long tw = std::min(4L, d - t);
      // Columns past the edge repeat the last one; their sums are not stored.
      const double* as[kRows];
      const double* at[4];
      for (long p = 0; p < kRows; ++p) as[p] = a + (s + std::min(p, sw - 1)) * n;
      for (long q = 0; q < 4; ++q) at[q] = a + (t + std::min(q, tw - 1)) * n;
      __m512d acc[4 * kRows];
      for (__m512d& v : acc) v = _mm512_setzero_pd();
      for (long k = 0; k < n8; k += 8) {
        const __m512d t0 = _mm512_loadu_pd(at[0] + k), t1 = _mm512_loadu_pd(at[1] + k),
                      t2 = _mm512_loadu_pd(at[2] + k), t3 = _mm512_loadu_pd(at[3] + k);
#pragma GCC unroll 6
        for (int p = 0; p < kRows; ++p) {
          const __m512d x = _mm512_loadu_pd(as[p] + k);
          acc[4 * p] = _mm512_fmadd_pd(x, t0, acc[4 * p]);
          acc[4 * p + 1] = _mm512_fmadd_pd(x, t1, acc[4 * p + 1]);
          acc[4 * p + 2] = _mm512_fmadd_pd(x, t2, acc[4 * p + 2]);
          acc[4 * p + 3] = _mm512_fmadd_pd(x, t3, acc[4 * p + 3]);
        }
      }
      alignas(64) double out[4 * kRows][8];
      for (long j = 0; j < 4 * kRows; ++j) _mm512_store_pd(out[j], acc[j]);
      for (long p = 0; p < sw; ++p)
        for (long q = 0; q < tw && t + q <= s + p; ++q) {
          const double* o = out[4 * p + q];
          double sum = ((o[0] + o[1]) + (o[2] + o[3])) + ((o[4] + o[5]) + (o[6] + o[7]));
          for (long k = n8; k < n; ++k) sum += as[p][k] * at[q][k];
          c[(t + q) * d + s + p] = sum;
        }
    }
  }
}

// c = A^T A (d by d, symmetric) for A = points scaled by the weights; c is resized (kept when it fits).
void gram(const Eigen::MatrixXd& a, Eigen::MatrixXd& c) {
  const auto d = a.cols();
  c.resize(d, d);
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (avx512) {
    gram_lower_avx512(a.data(), a.rows(), d, c.data());
  } else if (avx2) {
    gram_lower_avx2(a.data(), a.rows(), d, c.data());
  } else {
    c.setZero();
    c.selfadjointView<Eigen::Lower>().rankUpdate(a.transpose());
  }
  c.triangularView<Eigen::StrictlyUpper>() = c.transpose();
}

bool has_avx512() {
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  return avx512;
}

// dev_j = (x_j - centre) root_w_j for the rows of the column-major n by d x, with norm2_j = |x_j - centre|^2
// and norm4_j = sum_s (x_js - centre_s)^4, in one pass over x.
__attribute__((target("avx512f,fma"))) void scaled_deviations_avx512(const double* x, long n, long d,
                                                                     const double* centre,
                                                                     const double* root_w, double* dev,
                                                                     double* norm2, double* norm4) {
  std::fill(norm2, norm2 + n, 0.0);
  std::fill(norm4, norm4 + n, 0.0);
  for (long s = 0; s < d; ++s) {
    const __m512d c = _mm512_set1_pd(centre[s]);
    const double* xs = x + s * n;
    double* ds = dev + s * n;
    for (long j = 0; j < n; j += 8) {
      const __mmask8 m = j + 8 <= n ? __mmask8(0xff) : static_cast<__mmask8>((1u << (n - j)) - 1);
      const __m512d v = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, xs + j), c);
      const __m512d v2 = _mm512_mul_pd(v, v);
      _mm512_mask_storeu_pd(ds + j, m, _mm512_mul_pd(v, _mm512_maskz_loadu_pd(m, root_w + j)));
      _mm512_mask_storeu_pd(norm2 + j, m, _mm512_add_pd(_mm512_maskz_loadu_pd(m, norm2 + j), v2));
      _mm512_mask_storeu_pd(norm4 + j, m, _mm512_fmadd_pd(v2, v2, _mm512_maskz_loadu_pd(m, norm4 + j)));
    }
  }
}

__attribute__((target("avx512f"))) void scale_rows_avx512(double* a, long n, long d, const double* f) {
  for (long s = 0; s < d; ++s) {
    double* as = a + s * n;
    for (long j = 0; j < n; j += 8) {
      const __mmask8 m = j + 8 <= n ? __mmask8(0xff) : static_cast<__mmask8>((1u << (n - j)) - 1);
      _mm512_mask_storeu_pd(as + j, m,
                            _mm512_mul_pd(_mm512_maskz_loadu_pd(m, as + j), _mm512_maskz_loadu_pd(m, f + j)));
    }
  }
}

void scaled_deviations(const Eigen::MatrixXd& x, const Eigen::VectorXd& centre, const Eigen::ArrayXd& root_w,
                       Eigen::MatrixXd& dev, Eigen::ArrayXd& norm2, Eigen::ArrayXd& norm4) {
  dev.resize(x.rows(), x.cols());
  norm2.resize(x.rows());
  norm4.resize(x.rows());
  if (has_avx512()) {
    scaled_deviations_avx512(x.data(), x.rows(), x.cols(), centre.data(), root_w.data(), dev.data(),
                             norm2.data(), norm4.data());
    return;
  }
  dev = x.rowwise() - centre.transpose();
  norm2 = dev.rowwise().squaredNorm().array();
  norm4 = dev.array().square().square().rowwise().sum();
  dev.array().colwise() *= root_w;
}

void scale_rows(Eigen::MatrixXd& a, const Eigen::ArrayXd& f) {
  if (has_avx512())
    scale_rows_avx512(a.data(), a.rows(), a.cols(), f.data());
  else
    a.array().colwise() *= f;
}

__attribute__((target("avx512f,fma"))) void squared_distances_avx512(const double* x, long n, long d,
                                                                     const double* centre, double* out) {
  std::fill(out, out + n, 0.0);
  for (long s = 0; s < d; ++s) {
    const __m512d c = _mm512_set1_pd(centre[s]);
    const double* xs = x + s * n;
    for (long j = 0; j < n; j += 8) {
      const __mmask8 m = j + 8 <= n ? __mmask8(0xff) : static_cast<__mmask8>((1u << (n - j)) - 1);
      const __m512d v = _mm512_sub_pd(_mm512_maskz_loadu_pd(m, xs + j), c);
      _mm512_mask_storeu_pd(out + j, m, _mm512_fmadd_pd(v, v, _mm512_maskz_loadu_pd(m, out + j)));
    }
  }
}
}  // namespace

namespace detail {
Eigen::VectorXd squared_distances(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre) {
  if (!has_avx512()) return (points.rowwise() - centre.transpose()).rowwise().squaredNorm();
  Eigen::VectorXd out(points.rows());
  squared_distances_avx512(points.data(), points.rows(), points.cols(), centre.data(), out.data());
  return out;
}
}  // namespace detail

ShrunkCovariance shrunk_weighted_covariance(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                            const Eigen::VectorXd& weights, bool diagonal_only) {
  // Rows whose weight is 0, or below kNegligibleWeight times the largest, are left out: in the unit box
  // each changes an entry of Sigma by at most its weight, so all of them together by at most N * 1e-18.
  const double w_max = weights.size() > 0 ? weights.maxCoeff() : 0.0;
  std::vector<Eigen::Index> used;
  used.reserve(static_cast<size_t>(weights.size()));
  for (Eigen::Index i = 0; i < weights.size(); ++i)
    if (weights[i] > kNegligibleWeight * w_max) used.push_back(i);
  const auto n_used = static_cast<Eigen::Index>(used.size());
  const auto d = points.cols();
  // Buffers per thread, reused: fresh ones per kernel cost page faults comparable to the work.
  thread_local Eigen::MatrixXd dev, rows, sigma, b;
  Eigen::VectorXd w(n_used);
  const bool all_rows = 4 * n_used >= 3 * points.rows();
  if (all_rows) {
    // Few to leave out: all rows, the left-out ones with weight 0 (the same sums), without a strided copy.
    w = (weights.array() > kNegligibleWeight * w_max).select(weights, 0.0);
  } else {
    rows.resize(n_used, d);
    for (Eigen::Index j = 0; j < n_used; ++j) {
      rows.row(j) = points.row(used[static_cast<size_t>(j)]) - centre.transpose();
      w[j] = weights[used[static_cast<size_t>(j)]];
    }
  }
  ShrunkCovariance out;
  if (diagonal_only) {
    // Sigma_ss = sum_i omega_i (x_is - x_s)^2; lambda = 1 keeps only the diagonal (Appendix A).
    if (all_rows) dev = points.rowwise() - centre.transpose();
    const Eigen::MatrixXd& deviations = all_rows ? dev : rows;
    out.sigma = Eigen::MatrixXd::Zero(d, d);
    out.sigma.diagonal() = (deviations.array().square().colwise() * w.array()).colwise().sum().transpose();
    out.lambda = 1.0;
    return out;
  }
  // Gatz-Smith variance of each weighted mean (Appendix A), with sum omega = 1 and N omega_bar = 1:
  // Var(Sigma_st) = N/(N-1) sum_i omega_i^2 (w_ist - Sigma_st)^2 = N/(N-1) (A - 2 Sigma B + Sigma^2 C),
  // A_st = sum_i omega_i^2 dev_is^2 dev_it^2, B = sum_i omega_i^2 dev_i dev_i^T, C = sum_i omega_i^2.
  // Only sums over s != t are needed, so A reduces to O(N d): sum_st A_st = sum_i omega_i^2 |dev_i|^4.
  const Eigen::ArrayXd w2 = w.array().square();
  const Eigen::ArrayXd root_w = w.array().sqrt();
  // Sigma_st = sum_i omega_i [(x_i)_s - x_s][(x_i)_t - x_t] (2009 §5.1): one symmetric rank-k product of
  // the rows scaled by sqrt(omega_i), then B from the rows scaled once more.
  Eigen::ArrayXd norm2, norm4;
  if (all_rows)
    scaled_deviations(points, centre, root_w, dev, norm2, norm4);
  else
    scaled_deviations(rows, Eigen::VectorXd::Zero(d), root_w, dev, norm2, norm4);
  const double a_all = (w2 * norm2.square()).sum();
  const double a_diag = (w2 * norm4).sum();
  gram(dev, sigma);
  double lambda = 1.0;
  const auto n_positive = (weights.array() > 0.0).count();  // N of the Gatz-Smith factor N/(N-1)
  if (n_positive >= 2) {
    scale_rows(dev, root_w);
    gram(dev, b);
    const double sb_off =
        (sigma.array() * b.array()).sum() - (sigma.diagonal().array() * b.diagonal().array()).sum();
    const double ss_off = sigma.squaredNorm() - sigma.diagonal().squaredNorm();
    const double c = w2.sum();
    const double factor = static_cast<double>(n_positive) / static_cast<double>(n_positive - 1);
    // Each Var(Sigma_st) is a sum of squares; the sum is clamped at 0 against rounding.
    const double num = std::max(0.0, factor * ((a_all - a_diag) - 2.0 * sb_off + c * ss_off));
    lambda = ss_off > 0.0 ? std::clamp(num / ss_off, 0.0, 1.0) : 1.0;  // clamped, as Appendix A says
  }
  // Sigma* = lambda Phi + (1 - lambda) Sigma with Phi = diag(Sigma) (2009 §5.2).
  out.sigma = (1.0 - lambda) * sigma;
  out.sigma.diagonal() = sigma.diagonal();
  out.lambda = lambda;
  return out;
}

Eigen::VectorXd neighbourhood_weights(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                      double alpha, double kth_distance) {
  return detail::weights_from_distances(detail::squared_distances(points, centre), alpha, kth_distance);
}

}  // namespace procspace::kde
