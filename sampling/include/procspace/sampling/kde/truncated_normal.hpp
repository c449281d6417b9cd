// Robert (1995) truncated Gaussian simulation, and portable random variates drawn from std::mt19937_64,
// so that every KDE draw is reproducible from a seed on any standard library.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <random>

namespace procspace::kde {

using Rng = std::mt19937_64;

double uniform01(Rng& rng);        // in (0, 1), 53 random bits
double standard_normal(Rng& rng);  // Marsaglia's polar method

// One draw from N(0, 1) truncated to [a, b] (a < b; either may be infinite), Robert 1995 §2: translated
// exponential proposal (rate (a + sqrt(a^2 + 4)) / 2) in a tail, uniform proposal on short intervals, plain
// normal rejection when the interval holds the mode and is wide. Throws ParamError unless a < b.
double sample_truncated_standard_normal(double a, double b, Rng& rng);
// N(mean, sd^2) truncated to [lo, hi]. Throws ParamError if sd <= 0 or lo >= hi.
double sample_truncated_normal(double mean, double sd, double lo, double hi, Rng& rng);

// Mean and variance of N(0, 1) truncated to [a, b], for tests and diagnostics.
struct TruncatedMoments {
  double mean = 0.0;
  double variance = 0.0;
};
TruncatedMoments truncated_standard_normal_moments(double a, double b);

// Multivariate N(mean, L L^T) truncated to the unit box [0,1]^d. Robert (1995 §3) samples it with a Gibbs
// sampler whose 1-D conditionals are truncated normals; we first try exact rejection (draws that fall in the
// box are exact samples), and after max_rejections misses run gibbs_sweeps sweeps of the Gibbs sampler
// started at the mean clamped into the box.
struct TruncatedMvnOptions {
  int max_rejections = 64;
  int gibbs_sweeps = 20;
};
// chol_lower: d by d lower Cholesky factor L of the covariance.
Eigen::VectorXd sample_truncated_mvn_unit_box(const Eigen::VectorXd& mean, const Eigen::MatrixXd& chol_lower,
                                              Rng& rng, const TruncatedMvnOptions& options = {});
// Independent coordinates (diagonal covariance): exact, one Robert draw per coordinate.
Eigen::VectorXd sample_truncated_diagonal_unit_box(const Eigen::VectorXd& mean,
                                                   const Eigen::VectorXd& variances, Rng& rng);

}  // namespace procspace::kde
