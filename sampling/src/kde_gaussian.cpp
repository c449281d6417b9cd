#include <immintrin.h>
#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

#include "kde_gaussian.hpp"
#include "procspace/models/error.hpp"

namespace procspace::kde::detail {

namespace {

__attribute__((target("avx512f"))) __mmask8 tail_mask(long rows) {
  return rows >= 8 ? __mmask8(0xff) : rows <= 0 ? __mmask8(0) : static_cast<__mmask8>((1u << rows) - 1);
}

// Right-looking blocked Cholesky of the column-major d by d `a` (leading dimension d): each panel of 8
// columns is factored, then the trailing lower triangle is updated by 16-row by 4-column register tiles.
__attribute__((target("avx512f,fma"))) bool cholesky_avx512(double* a, long d) {
  constexpr long kPanel = 8;
  for (long j0 = 0; j0 < d; j0 += kPanel) {
    const long jw = std::min(kPanel, d - j0);
    for (long j = j0; j < j0 + jw; ++j) {
      double* cj = a + j * d;
      const double pivot = cj[j];
      if (!(pivot > 0.0)) return false;  // also NaN
      const double l = std::sqrt(pivot);
      cj[j] = l;
      const __m512d inv = _mm512_set1_pd(1.0 / l);
      for (long i = j + 1; i < d; i += 8) {
        const __mmask8 m = tail_mask(d - i);
        _mm512_mask_storeu_pd(cj + i, m, _mm512_mul_pd(_mm512_maskz_loadu_pd(m, cj + i), inv));
      }
      for (long k = j + 1; k < j0 + jw; ++k) {
        double* ck = a + k * d;
        const __m512d f = _mm512_set1_pd(cj[k]);
        for (long i = k; i < d; i += 8) {
          const __mmask8 m = tail_mask(d - i);
          _mm512_mask_storeu_pd(
              ck + i, m,
              _mm512_fnmadd_pd(_mm512_maskz_loadu_pd(m, cj + i), f, _mm512_maskz_loadu_pd(m, ck + i)));
        }
      }
    }
    // A22 -= P P^T with P the panel's rows below it. Columns past the edge repeat the last one (the same
    // values, stored last by their own column); rows above a column's diagonal are the unused upper part.
    const double* p = a + j0 * d;
    for (long k = j0 + jw; k < d; k += 4) {
      const long kw = std::min(4L, d - k);
      const long k1 = k + std::min(1L, kw - 1), k2 = k + std::min(2L, kw - 1), k3 = k + std::min(3L, kw - 1);
      double *c0 = a + k * d, *c1 = a + k1 * d, *c2 = a + k2 * d, *c3 = a + k3 * d;
      for (long i = k; i < d; i += 16) {
        const __mmask8 ma = tail_mask(d - i), mb = tail_mask(d - i - 8);
        __m512d a0 = _mm512_maskz_loadu_pd(ma, c0 + i), b0 = _mm512_maskz_loadu_pd(mb, c0 + i + 8);
        __m512d a1 = _mm512_maskz_loadu_pd(ma, c1 + i), b1 = _mm512_maskz_loadu_pd(mb, c1 + i + 8);
        __m512d a2 = _mm512_maskz_loadu_pd(ma, c2 + i), b2 = _mm512_maskz_loadu_pd(mb, c2 + i + 8);
        __m512d a3 = _mm512_maskz_loadu_pd(ma, c3 + i), b3 = _mm512_maskz_loadu_pd(mb, c3 + i + 8);
        for (long c = 0; c < jw; ++c) {
          const double* pc = p + c * d;
          const __m512d x = _mm512_maskz_loadu_pd(ma, pc + i), y = _mm512_maskz_loadu_pd(mb, pc + i + 8);
          __m512d f = _mm512_set1_pd(pc[k]);
          a0 = _mm512_fnmadd_pd(x, f, a0);
          b0 = _mm512_fnmadd_pd(y, f, b0);
          f = _mm512_set1_pd(pc[k1]);
          a1 = _mm512_fnmadd_pd(x, f, a1);
          b1 = _mm512_fnmadd_pd(y, f, b1);
          f = _mm512_set1_pd(pc[k2]);
          a2 = _mm512_fnmadd_pd(x, f, a2);
          b2 = _mm512_fnmadd_pd(y, f, b2);
          f = _mm512_set1_pd(pc[k3]);
          a3 = _mm512_fnmadd_pd(x, f, a3);
          b3 = _mm512_fnmadd_pd(y, f, b3);
        }
        _mm512_mask_storeu_pd(c3 + i, ma, a3);
        _mm512_mask_storeu_pd(c3 + i + 8, mb, b3);
        _mm512_mask_storeu_pd(c2 + i, ma, a2);
        _mm512_mask_storeu_pd(c2 + i + 8, mb, b2);
        _mm512_mask_storeu_pd(c1 + i, ma, a1);
        _mm512_mask_storeu_pd(c1 + i + 8, mb, b1);
        _mm512_mask_storeu_pd(c0 + i, ma, a0);
        _mm512_mask_storeu_pd(c0 + i + 8, mb, b0);
      }
    }
  }
  return true;
}

}  // namespace

bool cholesky_in_place(Eigen::MatrixXd& a) {
  static const bool avx512 = __builtin_cpu_supports("avx512f");
  if (avx512) return cholesky_avx512(a.data(), a.rows());
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(a);
  return llt.info() == Eigen::Success;
}

namespace {

// Householder reduction of the symmetric n by n column-major a (lower triangle read and overwritten) to
// tridiagonal form, diagonal diag[0, n) and off-diagonal off[0, n - 1) (LAPACK's dsytd2, lower, no Q).
// work: 2 n doubles.
__attribute__((target("avx512f,fma"))) void tridiagonalize_avx512(double* a, long n, double* diag,
                                                                  double* off, double* work) {
  double* v = work;
  double* p = work + n;
  for (long i = 0; i + 1 < n; ++i) {
    const long m = n - 1 - i;
    const double* x = a + i * n + i + 1;  // column i below the diagonal
    double xnorm2 = 0.0;
    for (long r = 1; r < m; ++r) xnorm2 += x[r] * x[r];
    const double alpha = x[0];
    diag[i] = a[i * n + i];
    if (xnorm2 == 0.0) {
      off[i] = alpha;
      continue;
    }
    // H = I - tau v v^T with v_0 = 1 maps x to beta e_1.
    const double beta = -std::copysign(std::sqrt(alpha * alpha + xnorm2), alpha);
    const double tau = (beta - alpha) / beta;
    const double scale = 1.0 / (alpha - beta);
    off[i] = beta;
    v[0] = 1.0;
    for (long r = 1; r < m; ++r) v[r] = x[r] * scale;
    // p = tau A22 v from the lower triangle of A22, one column at a time.
    double* a22 = a + (i + 1) * n + (i + 1);
    std::fill(p, p + m, 0.0);
    for (long j = 0; j < m; ++j) {
      const double* col = a22 + j * n;
      const __m512d vj = _mm512_set1_pd(v[j]);
      __m512d dot = _mm512_setzero_pd();
      for (long r = j + 1; r < m; r += 8) {
        const __mmask8 mk = tail_mask(m - r);
        const __m512d c = _mm512_maskz_loadu_pd(mk, col + r);
        dot = _mm512_fmadd_pd(c, _mm512_maskz_loadu_pd(mk, v + r), dot);
        _mm512_mask_storeu_pd(p + r, mk, _mm512_fmadd_pd(c, vj, _mm512_maskz_loadu_pd(mk, p + r)));
      }
      alignas(64) double lanes[8];
      _mm512_store_pd(lanes, dot);
      p[j] += col[j] * v[j] + (((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) +
                               ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7])));
    }
    double pv = 0.0;
    for (long r = 0; r < m; ++r) {
      p[r] *= tau;
      pv += p[r] * v[r];
    }
    const double alpha2 = -0.5 * tau * pv;
    for (long r = 0; r < m; ++r) p[r] += alpha2 * v[r];  // w = p - (tau / 2) (p . v) v
    // A22 -= v w^T + w v^T (lower triangle).
    for (long j = 0; j < m; ++j) {
      double* col = a22 + j * n;
      const __m512d wj = _mm512_set1_pd(-p[j]), vj = _mm512_set1_pd(-v[j]);
      for (long r = j; r < m; r += 8) {
        const __mmask8 mk = tail_mask(m - r);
        __m512d c = _mm512_maskz_loadu_pd(mk, col + r);
        c = _mm512_fmadd_pd(_mm512_maskz_loadu_pd(mk, v + r), wj, c);
        c = _mm512_fmadd_pd(_mm512_maskz_loadu_pd(mk, p + r), vj, c);
        _mm512_mask_storeu_pd(col + r, mk, c);
      }
    }
  }
  diag[n - 1] = a[(n - 1) * n + n - 1];
}

// Brackets [lo_k, hi_k] of the k-th largest eigenvalue of the symmetric tridiagonal (diag, off^2 = off2),
// hi_k - lo_k <= tol max(|lo_k|, |hi_k|), by bisection on Sturm counts (LAPACK's dstebz): the number of
// negative pivots of T - x I is the number of eigenvalues below x. 8 eigenvalues per vector and all
// vectors of a pass interleaved, so the divisions pipeline.
__attribute__((target("avx512f,avx512dq,fma"))) void bisect_eigenvalues_avx512(const double* diag,
                                                                               const double* off2, long n,
                                                                               double lo_all, double hi_all,
                                                                               double pivmin, double tol,
                                                                               double* lo, double* hi) {
  constexpr long kVectors = 16;
  const __m512d vpiv = _mm512_set1_pd(pivmin), vneg = _mm512_set1_pd(-pivmin), one = _mm512_set1_pd(1.0),
                zero = _mm512_setzero_pd(), half = _mm512_set1_pd(0.5), vtol = _mm512_set1_pd(tol);
  const long blocks = (n + 7) / 8;
  for (long g0 = 0; g0 < blocks; g0 += kVectors) {
    const long nv = std::min(kVectors, blocks - g0);
    __m512d vlo[kVectors], vhi[kVectors], need[kVectors], x[kVectors], q[kVectors], count[kVectors];
    __mmask8 valid[kVectors], open[kVectors];
    for (long j = 0; j < nv; ++j) {
      const long k0 = (g0 + j) * 8, kw = std::min(8L, n - k0);
      valid[j] = tail_mask(kw);
      vlo[j] = _mm512_set1_pd(lo_all);
      vhi[j] = _mm512_set1_pd(hi_all);
      alignas(64) double target[8];  // x is above the k-th largest iff count(x) >= n - k
      for (long t = 0; t < 8; ++t) target[t] = static_cast<double>(n - (k0 + std::min(t, kw - 1)));
      need[j] = _mm512_load_pd(target);
    }
    for (int iteration = 0; iteration < 4096; ++iteration) {
      __mmask8 any = 0;
      for (long j = 0; j < nv; ++j) {
        const __m512d width = _mm512_sub_pd(vhi[j], vlo[j]);
        // (the masked max: GCC 12 warns about the unmasked one's undefined source)
        const __m512d size = _mm512_mask_max_pd(zero, 0xff, _mm512_abs_pd(vhi[j]), _mm512_abs_pd(vlo[j]));
        x[j] = _mm512_mul_pd(_mm512_add_pd(vlo[j], vhi[j]), half);
        // Open while wider than the tolerance and the midpoint still splits the bracket.
        open[j] = _mm512_cmp_pd_mask(width, _mm512_mul_pd(vtol, size), _CMP_GT_OQ) &
                  _mm512_cmp_pd_mask(x[j], vlo[j], _CMP_GT_OQ) &
                  _mm512_cmp_pd_mask(x[j], vhi[j], _CMP_LT_OQ) & valid[j];
        any |= open[j];
        q[j] = _mm512_sub_pd(_mm512_set1_pd(diag[0]), x[j]);
        count[j] = zero;
      }
      if (!any) break;
      for (long i = 0;;) {
        for (long j = 0; j < nv; ++j) {
          __m512d qj = q[j];  // a pivot below pivmin in size counts as negative (dstebz)
          qj = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(_mm512_abs_pd(qj), vpiv, _CMP_LT_OQ), qj, vneg);
          count[j] = _mm512_mask_add_pd(count[j], _mm512_cmp_pd_mask(qj, zero, _CMP_LT_OQ), count[j], one);
          q[j] = qj;
        }
        if (++i == n) break;
        const __m512d di = _mm512_set1_pd(diag[i]), ei = _mm512_set1_pd(off2[i - 1]);
        for (long j = 0; j < nv; ++j) q[j] = _mm512_sub_pd(_mm512_sub_pd(di, x[j]), _mm512_div_pd(ei, q[j]));
      }
      for (long j = 0; j < nv; ++j) {
        const __mmask8 above = _mm512_cmp_pd_mask(count[j], need[j], _CMP_GE_OQ) & open[j];
        vhi[j] = _mm512_mask_blend_pd(above, vhi[j], x[j]);
        vlo[j] = _mm512_mask_blend_pd(open[j] & ~above, vlo[j], x[j]);
      }
    }
    for (long j = 0; j < nv; ++j) {
      _mm512_mask_storeu_pd(lo + (g0 + j) * 8, valid[j], vlo[j]);
      _mm512_mask_storeu_pd(hi + (g0 + j) * 8, valid[j], vhi[j]);
    }
  }
}

}  // namespace

Eigen::VectorXd decreasing_eigenvalues(const Kernel& k) {
  static const bool avx512 = __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  const auto n = k.mean.size();
  if (!k.diagonal() && avx512 && n > 1) {
    thread_local Eigen::MatrixXd a;  // reused: a fresh d by d matrix per kernel costs page faults
    a = k.covariance;
    Eigen::VectorXd diag(n), off(n), work(2 * n);
    tridiagonalize_avx512(a.data(), n, diag.data(), off.data(), work.data());
    const Eigen::ArrayXd off2 = off.head(n - 1).array().square();
    // Gershgorin: every eigenvalue of T lies in [lo_all, hi_all].
    double lo_all = std::numeric_limits<double>::infinity(), hi_all = -lo_all;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double r = (i > 0 ? std::abs(off[i - 1]) : 0.0) + (i + 1 < n ? std::abs(off[i]) : 0.0);
      lo_all = std::min(lo_all, diag[i] - r);
      hi_all = std::max(hi_all, diag[i] + r);
    }
    const double span = std::max(hi_all - lo_all, std::abs(hi_all));
    lo_all -= 4.0 * std::numeric_limits<double>::epsilon() * span;
    hi_all += 4.0 * std::numeric_limits<double>::epsilon() * span;
    const double pivmin = std::numeric_limits<double>::min() * std::max(1.0, off2.maxCoeff());
    Eigen::VectorXd lo(n), hi(n);
    bisect_eigenvalues_avx512(diag.data(), off2.data(), n, lo_all, hi_all, pivmin, kEigenvalueTolerance,
                              lo.data(), hi.data());
    return lo;
  }
  Eigen::VectorXd e =
      k.diagonal() ? Eigen::VectorXd(k.variances)
                   : Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.covariance, Eigen::EigenvaluesOnly)
                         .eigenvalues();
  std::sort(e.begin(), e.end(), std::greater<>());
  return e;
}

Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& m) {
  return 0.5 * (m + m.transpose());
}

Eigen::MatrixXd robust_cholesky(const Eigen::MatrixXd& cov) {
  Eigen::MatrixXd l = cov;
  if (cholesky_in_place(l)) {
    l.triangularView<Eigen::StrictlyUpper>().setZero();
    return l;
  }
  Eigen::LLT<Eigen::MatrixXd> llt(cov);
  const double scale = std::max(cov.diagonal().mean(), std::numeric_limits<double>::min());
  const auto n = cov.rows();
  for (double jitter = 1e-12; jitter <= 1.0; jitter *= 10.0) {
    llt.compute(cov + jitter * scale * Eigen::MatrixXd::Identity(n, n));
    if (llt.info() == Eigen::Success) return llt.matrixL();
  }
  throw ValidationError("KDE: covariance is not positive definite even after regularization");
}

double log_marginal(const Kernel& g, const std::vector<int>& idx, const Eigen::VectorXd& values) {
  const auto m = static_cast<Eigen::Index>(idx.size());
  const Eigen::VectorXd r = values - g.mean(idx);
  if (g.diagonal()) {
    const Eigen::VectorXd v = g.variances(idx);
    return -0.5 * (m * kLog2Pi + v.array().log().sum() + (r.array().square() / v.array()).sum());
  }
  const Eigen::MatrixXd l = robust_cholesky(g.covariance(idx, idx));
  const Eigen::VectorXd y = l.triangularView<Eigen::Lower>().solve(r);
  return -0.5 * (m * kLog2Pi + 2.0 * l.diagonal().array().log().sum() + y.squaredNorm());
}

Eigen::VectorXd draw_gaussian(const Kernel& g, const std::vector<int>& fixed, const Eigen::VectorXd& values,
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
    x(free) = sample_truncated_diagonal_unit_box(g.mean(free), g.variances(free), rng);
    return x;
  }
  if (fixed.empty()) return sample_truncated_mvn_unit_box(g.mean, g.chol, rng, options);
  // x_1|2 = x_1 + S_12 S_22^-1 (x_2 - mu_2), S_1|2 = S_11 - S_12 S_22^-1 S_21 (2009 §6.2).
  const Eigen::MatrixXd s12 = g.covariance(free, fixed);
  const Eigen::LLT<Eigen::MatrixXd> s22(g.covariance(fixed, fixed));
  const Eigen::VectorXd mean = g.mean(free) + s12 * s22.solve(values - g.mean(fixed));
  const Eigen::MatrixXd cov = symmetrized(g.covariance(free, free) - s12 * s22.solve(s12.transpose()));
  x(free) = sample_truncated_mvn_unit_box(mean, robust_cholesky(cov), rng, options);
  return x;
}

double local_product(const Kernel& g0, const Kernel& gi, Kernel* product) {
  const auto d = g0.mean.size();
  const Eigen::VectorXd r = g0.mean - gi.mean;
  if (g0.diagonal() && gi.diagonal()) {
    const Eigen::ArrayXd s = g0.variances.array() + gi.variances.array();
    if (product) {
      product->variances = g0.variances.array() * gi.variances.array() / s;  // (S0^-1 + Si^-1)^-1
      product->mean = gi.mean.array() + gi.variances.array() * r.array() / s;
      product->covariance.resize(0, 0);
      product->chol.resize(0, 0);
    }
    return -0.5 * (d * kLog2Pi + s.log().sum() + (r.array().square() / s).sum());
  }
  const Eigen::MatrixXd s0 = g0.full_covariance();
  const Eigen::MatrixXd si = gi.full_covariance();
  Eigen::MatrixXd l = s0 + si;
  if (!cholesky_in_place(l)) throw ValidationError("KDE: Sigma0 + Sigma_i is not positive definite");
  const auto lower = l.triangularView<Eigen::Lower>();
  const Eigen::VectorXd y = lower.solve(r);
  if (product) {
    // x'_i = x_i + S_i (S0 + S_i)^-1 (x0 - x_i); S'_i = S - S (S0 + S_i)^-1 S with S the smaller of the two,
    // which equals (S0^-1 + S_i^-1)^-1 and avoids cancellation.
    product->mean = gi.mean + si * l.transpose().triangularView<Eigen::Upper>().solve(y);
    const Eigen::MatrixXd& small = s0.trace() < si.trace() ? s0 : si;
    const Eigen::MatrixXd w = lower.solve(small);
    product->covariance = symmetrized(small - w.transpose() * w);
    product->variances = product->covariance.diagonal();
    product->chol = robust_cholesky(product->covariance);
  }
  return -0.5 * (d * kLog2Pi + 2.0 * l.diagonal().array().log().sum() + y.squaredNorm());
}

void split(const Constraints& constraints, std::vector<int>& idx, Eigen::VectorXd& values) {
  idx.clear();
  values.resize(static_cast<Eigen::Index>(constraints.size()));
  for (size_t j = 0; j < constraints.size(); ++j) {
    idx.push_back(static_cast<int>(constraints[j].index));
    values[static_cast<Eigen::Index>(j)] = constraints[j].value;
  }
}

}  // namespace procspace::kde::detail
