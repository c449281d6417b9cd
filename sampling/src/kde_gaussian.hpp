// Gaussian algebra shared by the KDE files (Talton et al. 2009 §6, Appendix B) on Kernels, read in place:
// conditioning, products, marginals and a small parallel loop. Private to sampling/src.
#pragma once
#include <Eigen/Core>
#include <functional>
#include <vector>

#include "procspace/models/parallel_for.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde::detail {

constexpr double kLog2Pi = 1.8378770664093453;
constexpr double kZeroDistanceSq = 1e-24;

// Relative width of the eigenvalue brackets of decreasing_eigenvalues.
constexpr double kEigenvalueTolerance = 0x1p-16;
// Eigenvalues of the kernel's covariance in decreasing order (its sorted variances when diagonal), or lower
// ends lo_k <= lambda_k of brackets with lambda_k <= lo_k / (1 - kEigenvalueTolerance) (full kernels with
// AVX-512: tridiagonalization and bisection, about 2.5x Eigen's solver at d = 100).
Eigen::VectorXd decreasing_eigenvalues(const Kernel& k);
// make_kernel for a covariance that is already exactly symmetric (taken over, not copied).
Kernel make_symmetric_kernel(const Eigen::VectorXd& mean, Eigen::MatrixXd covariance, double min_variance);
using procspace::parallel_for;  // the small parallel loop (procspace/models/parallel_for.hpp)
Eigen::MatrixXd symmetrized(const Eigen::MatrixXd& m);
// In-place Cholesky factor L (lower triangle; the strict upper triangle is left undefined) of the
// symmetric positive definite matrix whose lower triangle `a` holds; false if a pivot is not positive.
// AVX-512 where the CPU has it (about 5x Eigen's LLT at d = 100), Eigen's LLT otherwise.
bool cholesky_in_place(Eigen::MatrixXd& a);
// Cholesky of a covariance that should be positive definite but may have lost it to rounding: adds a growing
// multiple of the identity (relative to the mean diagonal) until the factorization succeeds.
Eigen::MatrixXd robust_cholesky(const Eigen::MatrixXd& cov);
// log G(x; mean, Sigma) restricted to the given coordinates (2009 Appendix B).
double log_marginal(const Kernel& g, const std::vector<int>& idx, const Eigen::VectorXd& values);
// Draws x ~ g conditioned on x_F = values (2009 §6.2), the free coordinates truncated to [0,1]; without
// constraints a full kernel's cached Cholesky factor is used.
Eigen::VectorXd draw_gaussian(const Kernel& g, const std::vector<int>& fixed, const Eigen::VectorXd& values,
                              Rng& rng, const TruncatedMvnOptions& options);
// The i-th summand of 2009 §6.1: G(x0; x_i, S0 + S_i) G(x; x'_i, S'_i); returns log of the constant and,
// when product is not null, stores G(x; x'_i, S'_i) there (factored, ready to draw from).
double local_product(const Kernel& g0, const Kernel& gi, Kernel* product);
// Constraint indices and values as two arrays.
void split(const Constraints& constraints, std::vector<int>& idx, Eigen::VectorXd& values);
// |x_i - centre|^2 for the rows of points (N by d), AVX-512 where the CPU has it (kde_shrinkage.cpp).
Eigen::VectorXd squared_distances(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre);
// omega_i of 2009 §5.1 from the squared distances to the centre (kde_shrinkage.cpp).
Eigen::VectorXd weights_from_distances(const Eigen::VectorXd& dist_sq, double alpha, double kth_distance);

}  // namespace procspace::kde::detail
