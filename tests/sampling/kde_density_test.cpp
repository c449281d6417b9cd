// Density estimation of the KDE baseline: Robert's sampler, kernels, Appendix B stability, shrinkage,
// fixed vs adaptive bandwidth (Talton et al. 2008 §4, 2009 §5 and Appendices A-B).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "kde_test_points.hpp"
#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/density.hpp"
#include "procspace/sampling/kde/truncated_normal.hpp"

namespace procspace::kde {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using test::uniform_points;

// Two clusters in 2-D: a thin tilted segment and a round blob (a density a single bandwidth fits badly).
Eigen::MatrixXd clustered_2d(int n, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd x(n, 2);
  for (int i = 0; i < n; ++i) {
    if (i % 2 == 0) {
      const double t = uniform01(rng);
      x(i, 0) = 0.1 + 0.4 * t + 0.004 * standard_normal(rng);
      x(i, 1) = 0.1 + 0.3 * t + 0.004 * standard_normal(rng);
    } else {
      x(i, 0) = 0.7 + 0.07 * standard_normal(rng);
      x(i, 1) = 0.7 + 0.07 * standard_normal(rng);
    }
  }
  return x.cwiseMax(0.0).cwiseMin(1.0);
}

struct Interval {
  double a, b;
};

TEST(KdeTruncatedNormal, MatchesTruncatedMomentsIncludingFarTails) {
  const Interval cases[] = {{-1.0, 2.0}, {-0.1, 0.1}, {0.5, 0.7},    {-3.0, kInf},  {3.0, kInf},
                            {8.0, kInf}, {8.0, 8.5},  {-kInf, -6.0}, {-20.0, 20.0}, {12.0, 30.0}};
  Rng rng(42);
  const int n = 40000;
  for (const Interval& c : cases) {
    double sum = 0.0, sum_sq = 0.0;
    for (int i = 0; i < n; ++i) {
      const double z = sample_truncated_standard_normal(c.a, c.b, rng);
      ASSERT_GE(z, c.a);
      ASSERT_LE(z, c.b);
      sum += z;
      sum_sq += z * z;
    }
    const double mean = sum / n;
    const double var = sum_sq / n - mean * mean;
    const TruncatedMoments m = truncated_standard_normal_moments(c.a, c.b);
    EXPECT_NEAR(mean, m.mean, 5.0 * std::sqrt(m.variance / n) + 1e-12) << "[" << c.a << ", " << c.b << "]";
    EXPECT_NEAR(var, m.variance, 0.05 * m.variance) << "[" << c.a << ", " << c.b << "]";
  }
}

TEST(KdeTruncatedNormal, RejectsEmptyIntervalsAndBadDeviation) {
  Rng rng(1);
  EXPECT_THROW(sample_truncated_standard_normal(1.0, 1.0, rng), Error);
  EXPECT_THROW(sample_truncated_normal(0.5, 0.0, 0.0, 1.0, rng), Error);
}

TEST(KdeDensity, KernelsIntegrateToOne) {
  const Eigen::MatrixXd x = clustered_2d(20, 3);
  for (Bandwidth b : {Bandwidth::kFixed, Bandwidth::kAdaptive}) {
    KdeOptions o;
    o.bandwidth = b;
    const KernelDensity f(x, o);
    // Midpoint rule over a box holding every kernel's mass (kernels sit in [0,1]^2 with sd < 0.15); the
    // step is below the smallest kernel deviation, where the rule is accurate to far better than 1e-3.
    const double lo = -0.5, hi = 1.5, h = 0.0025;
    double total = 0.0;
    for (double u = lo + h / 2; u < hi; u += h)
      for (double v = lo + h / 2; v < hi; v += h) total += std::exp(f.log_density(Eigen::Vector2d(u, v)));
    EXPECT_NEAR(total * h * h, 1.0, 2e-3);
  }
}

TEST(KdeDensity, LogLikelihoodIsStableFarAwayAndMatchesDirectValue) {
  const Eigen::MatrixXd x = uniform_points(100, 72, 5);
  const KernelDensity f(x, {});
  // Direct value where it is representable: 1/N sum exp(L_i).
  const Eigen::VectorXd near = x.row(3).transpose().array() + 0.001;
  double direct = 0.0;
  for (size_t i = 0; i < f.size(); ++i) direct += std::exp(f.kernel(i).log_pdf(near));
  direct /= static_cast<double>(f.size());
  ASSERT_TRUE(std::isfinite(std::log(direct)) && direct > 0.0);
  EXPECT_NEAR(f.log_density(near), std::log(direct), 1e-9 * std::abs(std::log(direct)));
  // Far points: every exp(L_i) underflows, the shifted sum stays finite.
  for (double far : {2.0, 10.0, 1e3}) {
    const Eigen::VectorXd p = Eigen::VectorXd::Constant(72, far);
    double naive = 0.0;
    for (size_t i = 0; i < f.size(); ++i) naive += std::exp(f.kernel(i).log_pdf(p));
    EXPECT_EQ(naive, 0.0) << "test point should underflow naively";
    const double l = f.log_density(p);
    EXPECT_TRUE(std::isfinite(l)) << far;
    EXPECT_LT(l, -1e3);
  }
}

TEST(KdeDensity, FixedBandwidthIsScaledSampleVariance) {
  const Eigen::MatrixXd x = uniform_points(50, 3, 9);
  KdeOptions o;
  o.bandwidth = Bandwidth::kFixed;
  o.c = 0.25;
  const KernelDensity f(x, o);
  const Eigen::RowVectorXd mean = x.colwise().mean();
  for (int s = 0; s < 3; ++s) {
    const double var = (x.col(s).array() - mean[s]).square().mean();  // 2008 §4, 1/N
    EXPECT_NEAR(f.kernel(7).variances[s], 0.25 * var + o.min_variance, 1e-12);
  }
  EXPECT_TRUE(f.kernel(7).diagonal());
}

TEST(KdeShrinkage, LambdaInUnitIntervalAndOneForTinyNeighbourhoods) {
  // Three points in 40-D: off-diagonal covariances are pure noise, the estimate shrinks fully.
  const Eigen::MatrixXd few = uniform_points(3, 40, 11);
  const Eigen::VectorXd equal = Eigen::VectorXd::Constant(3, 1.0 / 3.0);
  const ShrunkCovariance s = shrunk_weighted_covariance(few, Eigen::VectorXd::Constant(40, 0.5), equal);
  EXPECT_GT(s.lambda, 0.85);
  EXPECT_LE(s.lambda, 1.0);
  // Many points with strong correlation: little shrinkage.
  Rng rng(2);
  Eigen::MatrixXd corr(2000, 3);
  for (int i = 0; i < 2000; ++i) {
    const double t = standard_normal(rng);
    corr.row(i) << t, t + 0.1 * standard_normal(rng), -t + 0.1 * standard_normal(rng);
  }
  const Eigen::VectorXd w = Eigen::VectorXd::Constant(2000, 1.0 / 2000.0);
  const ShrunkCovariance big = shrunk_weighted_covariance(corr, Eigen::VectorXd::Zero(3), w);
  EXPECT_GE(big.lambda, 0.0);
  EXPECT_LT(big.lambda, 0.01);
  EXPECT_NEAR(big.sigma(0, 1), (1.0 - big.lambda) * corr.col(0).dot(corr.col(1)) / 2000.0, 1e-9);
  // Every adaptive kernel, high-dimensional and few points: its lambda is the one of its own §5.1
  // neighbourhood (k = d), strictly inside (0, 1) (the estimate, not the clamp, decides it).
  const Eigen::MatrixXd points = uniform_points(30, 20, 4);
  const KernelDensity f(points, {});
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::VectorXd x = points.row(Eigen::Index(i)).transpose();
    std::vector<double> dist;
    for (Eigen::Index j = 0; j < points.rows(); ++j)
      if (j != Eigen::Index(i)) dist.push_back((points.row(j) - x.transpose()).norm());
    std::sort(dist.begin(), dist.end());
    const Eigen::VectorXd w = neighbourhood_weights(points, x, 1.0, dist[19]);
    EXPECT_NEAR(f.kernel(i).lambda, shrunk_weighted_covariance(points, x, w).lambda, 1e-12) << i;
    EXPECT_GT(f.kernel(i).lambda, 0.0) << i;
    EXPECT_LT(f.kernel(i).lambda, 1.0) << i;
  }
}

TEST(KdeShrinkage, NeighbourhoodWeightsFollowTheKthNeighbourScale) {
  Eigen::MatrixXd x(4, 1);
  x << 0.0, 0.1, 0.2, 0.9;
  const Eigen::VectorXd w = neighbourhood_weights(x, Eigen::VectorXd::Constant(1, 0.0), 1.0, 0.1);
  ASSERT_EQ(w.size(), 4);
  EXPECT_EQ(w[0], 0.0);  // the centre itself carries no shape information
  EXPECT_NEAR(w.sum(), 1.0, 1e-12);
  EXPECT_NEAR(w[2] / w[1], std::exp(-0.5 * (0.04 - 0.01) / 0.01), 1e-12);
}

TEST(KdeDensity, AdaptiveBeatsFixedOnHeldOutClusteredData) {
  const Eigen::MatrixXd train = clustered_2d(300, 21);
  const Eigen::MatrixXd test = clustered_2d(300, 22);
  KdeOptions adaptive;
  const double l_adaptive = KernelDensity(train, adaptive).mean_log_likelihood(test);
  double best_fixed = -kInf;
  for (double c : {0.0, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2}) {  // 0 = Silverman
    KdeOptions fixed;
    fixed.bandwidth = Bandwidth::kFixed;
    fixed.c = c;
    best_fixed = std::max(best_fixed, KernelDensity(train, fixed).mean_log_likelihood(test));
  }
  EXPECT_GT(l_adaptive, best_fixed + 0.1) << "adaptive " << l_adaptive << " vs best fixed " << best_fixed;
}

TEST(KdeDensity, RejectsLandmarksOutsideTheUnitBox) {
  Eigen::MatrixXd x = uniform_points(5, 3, 1);
  x(2, 1) = 1.5;
  EXPECT_THROW(KernelDensity(x, {}), Error);
  x(2, 1) = std::nan("");
  EXPECT_THROW(KernelDensity(x, {}), Error);
}

}  // namespace
}  // namespace procspace::kde
