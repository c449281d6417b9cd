// The KDE's fast paths equal the brute-force formulas: the two-product shrinkage of 2009 Appendix A, and the
// kernel choice of local sampling (2009 §6.1) by rejection from bounds that dominate the exact weights.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "kde_test_points.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {
namespace {

using test::uniform_points;

// Tight clusters far apart (sd `spread` around `clusters` uniform centres), clamped into the unit box.
Eigen::MatrixXd clustered(int n, int d, int clusters, double spread, uint64_t seed) {
  Rng rng(seed);
  const Eigen::MatrixXd centres = uniform_points(clusters, d, seed + 1);
  Eigen::MatrixXd x(n, d);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < d; ++s)
      x(i, s) = std::clamp(centres(i % clusters, s) + spread * standard_normal(rng), 0.0, 1.0);
  return x;
}

// Appendix A written out entry by entry: Sigma, Var(Sigma_st) with the Gatz-Smith estimate, lambda.
ShrunkCovariance brute_force_shrinkage(const Eigen::MatrixXd& x, const Eigen::VectorXd& centre,
                                       const Eigen::VectorXd& w) {
  const auto n = x.rows(), d = x.cols();
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(d, d);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index s = 0; s < d; ++s)
      for (Eigen::Index t = 0; t < d; ++t)
        sigma(s, t) += w[i] * (x(i, s) - centre[s]) * (x(i, t) - centre[t]);
  const double n_pos = static_cast<double>((w.array() > 0.0).count());
  double num = 0.0, den = 0.0;
  for (Eigen::Index s = 0; s < d; ++s)
    for (Eigen::Index t = 0; t < d; ++t) {
      if (s == t) continue;
      double var = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        const double wist = (x(i, s) - centre[s]) * (x(i, t) - centre[t]);
        var += w[i] * w[i] * (wist - sigma(s, t)) * (wist - sigma(s, t));
      }
      num += n_pos / (n_pos - 1.0) * var;
      den += sigma(s, t) * sigma(s, t);
    }
  ShrunkCovariance out;
  out.lambda = std::clamp(num / den, 0.0, 1.0);
  out.sigma = (1.0 - out.lambda) * sigma;
  out.sigma.diagonal() = sigma.diagonal();
  return out;
}

TEST(KdeFastPaths, ShrinkageEqualsTheEntryByEntryFormula) {
  struct Case {
    int n, d;
    double alpha;
  };
  bool partial = false;
  // The last two: d = 100 (whole vector blocks), and weights so narrow that most rows are left out.
  for (const Case c :
       {Case{40, 6, 1.0}, Case{200, 30, 0.5}, Case{12, 20, 2.0}, Case{300, 100, 0.7}, Case{240, 41, 0.05}}) {
    const Eigen::MatrixXd x = clustered(c.n, c.d, 3, 0.1, static_cast<uint64_t>(c.n));
    const Eigen::VectorXd centre = x.row(1).transpose();
    const Eigen::VectorXd w = neighbourhood_weights(x, centre, c.alpha, 0.3);
    ASSERT_EQ(w[1], 0.0);  // the centre's own weight, so one weight is exactly zero
    const ShrunkCovariance fast = shrunk_weighted_covariance(x, centre, w);
    const ShrunkCovariance slow = brute_force_shrinkage(x, centre, w);
    EXPECT_NEAR(fast.lambda, slow.lambda, 1e-10) << c.n << " x " << c.d;
    EXPECT_LE((fast.sigma - slow.sigma).cwiseAbs().maxCoeff(), 1e-12 * slow.sigma.cwiseAbs().maxCoeff())
        << c.n << " x " << c.d;
    EXPECT_TRUE(fast.sigma.isApprox(fast.sigma.transpose(), 0.0));
    partial = partial || (slow.lambda > 0.0 && slow.lambda < 1.0);
  }
  EXPECT_TRUE(partial) << "no case where the shrinkage is neither none nor full";
}

// log G(x0; x_i, S0 + S_i) from full matrices.
double brute_force_log_weight(const Kernel& s0, const Kernel& ki) {
  const Eigen::MatrixXd s = s0.full_covariance() + ki.full_covariance();
  const Eigen::LLT<Eigen::MatrixXd> llt(s);
  const Eigen::MatrixXd l = llt.matrixL();
  const Eigen::VectorXd y = l.triangularView<Eigen::Lower>().solve(s0.mean - ki.mean);
  const double d = static_cast<double>(s0.mean.size());
  return -0.5 *
         (d * std::log(2.0 * std::numbers::pi) + 2.0 * l.diagonal().array().log().sum() + y.squaredNorm());
}

void expect_local_weights_match(const KernelDensity& f, const Kernel& s0, const char* label) {
  LocalSampler sampler(f, s0);
  for (size_t i = 0; i < f.size(); ++i) {
    const double exact = brute_force_log_weight(s0, f.kernel(i));
    const double tolerance = 1e-9 * std::max(1.0, std::abs(exact));  // where the bound is the weight itself
    EXPECT_GE(sampler.log_bound(i), exact - tolerance) << label << ": kernel " << i << " bound below weight";
    EXPECT_NEAR(sampler.log_weight(i), exact, tolerance) << label << ": kernel " << i;
  }
}

TEST(KdeFastPaths, LocalBoundsDominateAndWeightsEqualBruteForce) {
  const Eigen::MatrixXd spread = uniform_points(60, 5, 3);
  const Eigen::MatrixXd far_apart = clustered(120, 12, 6, 0.02, 4);
  for (bool diagonal : {false, true}) {
    KdeOptions o;
    o.diagonal = diagonal;
    for (const Eigen::MatrixXd* x : {&spread, &far_apart}) {
      const KernelDensity f(*x, o);
      const Eigen::VectorXd x0 = x->row(2).transpose();
      const Kernel local_s0 = f.local_kernel(x0, 0.2);
      const Kernel full_s0 = make_kernel(x0, 0.01 * f.local_kernel(x0, 1.0).full_covariance(), 0.0);
      const Kernel iso_s0 =
          make_diagonal_kernel(x0, Eigen::VectorXd::Constant(x0.size(), 1e-3), 0.0);  // Sigma0 = 0.001 I
      expect_local_weights_match(f, local_s0, diagonal ? "diagonal f, local S0" : "full f, local S0");
      expect_local_weights_match(f, full_s0, diagonal ? "diagonal f, narrow S0" : "full f, narrow S0");
      expect_local_weights_match(f, iso_s0, diagonal ? "diagonal f, isotropic S0" : "full f, isotropic S0");
    }
  }
}

// The same at the sizes where the vector kernels (Cholesky, tridiagonalization, eigenvalue bisection, the
// Gram products) run whole blocks and a partial one: d = 37 and 100.
TEST(KdeFastPaths, LocalBoundsDominateAtLargerDimensions) {
  for (const int d : {37, 100}) {
    const KernelDensity f(clustered(3 * d, d, 4, 0.06, static_cast<uint64_t>(d)), {});
    const Eigen::VectorXd x0 = f.landmarks().row(1).transpose();
    expect_local_weights_match(f, f.local_kernel(x0, 0.5), "local S0");
    expect_local_weights_match(f, make_diagonal_kernel(x0, Eigen::VectorXd::Constant(d, 2e-3), 0.0),
                               "isotropic S0");
  }
}

// Each kernel's cached factor is the Cholesky factor of its covariance (Eigen's LLT), lower triangular.
TEST(KdeFastPaths, KernelFactorsEqualEigenCholesky) {
  for (const int d : {1, 2, 7, 8, 9, 16, 17, 33, 100}) {
    const Eigen::MatrixXd x = clustered(std::max(3 * d, 12), d, 3, 0.05, static_cast<uint64_t>(d) + 40);
    const KernelDensity f(x, {});
    for (size_t i = 0; i < 3; ++i) {
      const Kernel& k = f.kernel(i);
      const Eigen::MatrixXd expected = Eigen::LLT<Eigen::MatrixXd>(k.covariance).matrixL();
      EXPECT_LE((k.chol - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff())
          << "d " << d << ", kernel " << i;
      EXPECT_TRUE(k.chol.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().isZero(0.0));
      EXPECT_NEAR(k.log_det, 2.0 * expected.diagonal().array().log().sum(),
                  1e-10 * std::abs(k.log_det) + 1e-12);
    }
  }
}

// The rejection sampler's index has the distribution w_i / sum_j w_j of 2009 §6.1 (brute-force weights).
TEST(KdeFastPaths, LocalIndexHasTheExactDistribution) {
  const KernelDensity f(clustered(40, 5, 4, 0.08, 21), {});
  const Kernel s0 = f.local_kernel(f.landmarks().row(3).transpose(), 0.5);
  Eigen::VectorXd log_w(static_cast<Eigen::Index>(f.size())), log_u(log_w.size());
  LocalSampler sampler(f, s0);
  for (size_t i = 0; i < f.size(); ++i) {
    log_w[static_cast<Eigen::Index>(i)] = brute_force_log_weight(s0, f.kernel(i));
    log_u[static_cast<Eigen::Index>(i)] = sampler.log_bound(i);
  }
  const Eigen::ArrayXd p = (log_w.array() - log_sum_exp(log_w)).exp();
  const Eigen::ArrayXd q = (log_u.array() - log_sum_exp(log_u)).exp();
  // The bounds alone would give another distribution: the test can tell them apart.
  ASSERT_GT(0.5 * (p - q).abs().sum(), 0.04);
  constexpr int kDraws = 100000;
  Eigen::ArrayXd freq = Eigen::ArrayXd::Zero(p.size());
  Rng rng(8);
  for (int t = 0; t < kDraws; ++t) freq[static_cast<Eigen::Index>(sampler.draw_index(rng))] += 1.0 / kDraws;
  // 1e5 multinomial draws over 40 kernels: total variation ~0.008 (sum_i sqrt(p_i / (2 pi n)) / 2).
  EXPECT_LT(0.5 * (freq - p).abs().sum(), 0.02);
  EXPECT_LT(sampler.exact_evaluations(), f.size() + 1);
}

TEST(KdeFastPaths, NarrowSigma0FactorsFewKernels) {
  // Far-apart clusters and a narrow Sigma0: the other clusters' kernels are never proposed.
  const Eigen::MatrixXd far_apart = clustered(120, 12, 6, 0.02, 4);
  const KernelDensity f(far_apart, {});
  const Kernel s0 =
      make_diagonal_kernel(far_apart.row(0).transpose(), Eigen::VectorXd::Constant(12, 1e-4), 0.0);
  LocalSampler sampler(f, s0);
  Rng rng(3);
  for (int t = 0; t < 50; ++t) sampler.draw(rng);
  EXPECT_LT(sampler.exact_evaluations(), f.size() / 2);
  EXPECT_GE(sampler.exact_evaluations(), 1u);
}

// Each adaptive kernel equals §5.1-5.2 composed from the public pieces, with x_d(k) found by sorting.
TEST(KdeFastPaths, AdaptiveKernelsEqualTheirDefinition) {
  Eigen::MatrixXd x = clustered(50, 6, 3, 0.05, 14);
  x.row(7) = x.row(3);  // a duplicate landmark: distance 0 is not a neighbour
  KdeOptions o;
  o.k = 4;
  o.alpha = 0.7;
  const KernelDensity f(x, o);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Eigen::VectorXd c = x.row(i).transpose();
    std::vector<double> dist;
    for (Eigen::Index j = 0; j < x.rows(); ++j)
      if ((x.row(j).transpose() - c).squaredNorm() > 1e-24) dist.push_back((x.row(j).transpose() - c).norm());
    std::sort(dist.begin(), dist.end());
    const Eigen::VectorXd w = neighbourhood_weights(x, c, o.alpha, dist[3]);
    const ShrunkCovariance s = shrunk_weighted_covariance(x, c, w);
    const Kernel expected = make_kernel(c, s.sigma, o.min_variance);
    const Kernel& actual = f.kernel(static_cast<size_t>(i));
    EXPECT_LE((actual.covariance - expected.covariance).cwiseAbs().maxCoeff(),
              1e-12 * expected.covariance.cwiseAbs().maxCoeff())
        << i;
    EXPECT_NEAR(actual.lambda, s.lambda, 1e-12) << i;
  }
}

TEST(KdeFastPaths, ThreadedBuildEqualsSerialBuild) {
  const Eigen::MatrixXd x = clustered(90, 7, 3, 0.05, 12);
  KdeOptions serial, threaded;
  serial.threads = 1;
  threaded.threads = 3;
  const KernelDensity a(x, serial), b(x, threaded);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.kernel(i).covariance, b.kernel(i).covariance) << i;
    EXPECT_EQ(a.kernel(i).lambda, b.kernel(i).lambda) << i;
  }
}

// sample_local is one draw of a fresh LocalSampler; a sampler that keeps its computed weights draws the same
// sequence again from the same seed.
TEST(KdeFastPaths, LocalSamplerDrawsLikeSampleLocal) {
  const KernelDensity f(clustered(80, 6, 4, 0.05, 9), {});
  const Kernel s0 = f.local_kernel(f.landmarks().row(5).transpose(), 0.5);
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Rng a(seed), b(seed);
    EXPECT_EQ(LocalSampler(f, s0).draw(a), f.sample_local(s0, b));
  }
  LocalSampler first(f, s0), second(f, s0);
  Rng a(11), b(11);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(first.draw(a), second.draw(b));
}

}  // namespace
}  // namespace procspace::kde
