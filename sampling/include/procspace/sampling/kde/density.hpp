// Gaussian-kernel Parzen density over landmarks in normalized parameter space [0,1]^d, with the fixed
// bandwidth of Talton et al. 2008 §4 or the adaptive, shrunk bandwidth of Talton et al. 2009 §5, and the
// sampling schemes of 2009 §6 (global, local around x0, constrained), all truncated to [0,1]^d.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <vector>

#include "procspace/sampling/kde/truncated_normal.hpp"

namespace procspace::kde {

enum class Bandwidth { kFixed, kAdaptive };

struct KdeOptions {
  Bandwidth bandwidth = Bandwidth::kAdaptive;
  // Fixed (2008 §4): Sigma_kk = c * sample variance of parameter k. c <= 0 picks Silverman's rule of thumb
  // for product Gaussian kernels, c = (4 / ((d + 2) N))^(2 / (d + 4)).
  double c = 0.0;
  // Adaptive (2009 §5.1): weights G(x_i; x, alpha ||x - x_d(k)||^2 I); k <= 0 means k = d, as in the paper.
  double alpha = 1.0;
  int k = 0;
  // Force lambda = 1 (2009 Appendix A): diagonal bandwidths, the fast path for large d.
  bool diagonal = false;
  // Added to every bandwidth's diagonal so kernels stay proper when landmarks agree on a parameter.
  double min_variance = 1e-6;
  // Threads that build the adaptive kernels; 0 = std::thread::hardware_concurrency(). Same result for any.
  int threads = 0;
  TruncatedMvnOptions truncation;
};

// Fixed-mean distance-weighted covariance about a centre (2009 §5.1), shrunk toward its diagonal with the
// weighted Schäfer-Strimmer intensity and the Gatz-Smith variance estimate (2009 Appendix A).
struct ShrunkCovariance {
  Eigen::MatrixXd sigma;  // d by d, Sigma* = lambda Phi + (1 - lambda) Sigma (no min_variance added)
  double lambda = 1.0;    // clamped to [0, 1]
};
// points: N by d; weights: N normalized weights omega_i (sum 1). diagonal_only skips the off-diagonal work
// and returns lambda = 1.
ShrunkCovariance shrunk_weighted_covariance(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                            const Eigen::VectorXd& weights, bool diagonal_only = false);
// omega_i of 2009 §5.1: G(x_i; centre, alpha r^2 I) normalized, with r the distance from the centre to its
// k-th nearest landmark other than itself (points at distance 0 get weight 0). Empty if no point differs.
Eigen::VectorXd neighbourhood_weights(const Eigen::MatrixXd& points, const Eigen::VectorXd& centre,
                                      double alpha, double kth_distance);

// One Gaussian kernel G(x; mean, Sigma) with its Cholesky factor cached.
struct Kernel {
  Eigen::VectorXd mean;
  Eigen::VectorXd variances;   // diagonal of Sigma
  Eigen::MatrixXd covariance;  // d by d; empty for a diagonal kernel
  Eigen::MatrixXd chol;        // lower L with Sigma = L L^T; empty for a diagonal kernel
  double log_det = 0.0;        // log |Sigma| = 2 sum log L_ss (2009 Appendix B)
  double lambda = 1.0;         // shrinkage intensity that produced Sigma

  bool diagonal() const { return chol.size() == 0; }
  Eigen::MatrixXd full_covariance() const;
  // L(x; mean, Sigma) of 2009 Appendix B: finite for every finite x.
  double log_pdf(const Eigen::VectorXd& x) const;
};
// Builds the kernel from a symmetric covariance: adds min_variance to the diagonal, factors it, and throws
// ValidationError naming the failure if it is not positive definite.
Kernel make_kernel(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance, double min_variance);
Kernel make_diagonal_kernel(const Eigen::VectorXd& mean, const Eigen::VectorXd& variances,
                            double min_variance);

// A parameter held at a value (normalized, in [0,1]) during constrained sampling (2009 §6.2).
struct Constraint {
  size_t index = 0;
  double value = 0.0;
};
using Constraints = std::vector<Constraint>;

class LocalSampler;

class KernelDensity {
 public:
  // landmarks: N by d, one point of [0,1]^d per row (N >= 1). Throws ParamError for an empty set, NaN or
  // values outside [0,1], naming the row.
  KernelDensity(Eigen::MatrixXd landmarks, KdeOptions options = {});
  ~KernelDensity();
  KernelDensity(const KernelDensity&);
  KernelDensity& operator=(const KernelDensity&) = delete;

  size_t size() const { return kernels_.size(); }
  size_t dim() const { return static_cast<size_t>(landmarks_.cols()); }
  const Eigen::MatrixXd& landmarks() const { return landmarks_; }
  const KdeOptions& options() const { return options_; }
  const Kernel& kernel(size_t i) const { return kernels_.at(i); }

  // log f^(x) = log (1/N sum_i K_i(x)) with the max shift of 2009 Appendix B: finite for finite x.
  double log_density(const Eigen::VectorXd& x) const;
  // Mean log f^ over the rows of points (M by d), e.g. held-out landmarks.
  double mean_log_likelihood(const Eigen::MatrixXd& points) const;

  // Sigma_0 at an arbitrary x0 (2009 §6.1): §5.1's weighted covariance with the given k and alpha, shrunk
  // as in Appendix A (diagonal when options().diagonal). k <= 0 means 10 d ("an order of magnitude larger").
  Kernel local_kernel(const Eigen::VectorXd& x0, double alpha, int k = 0) const;

  // x ~ f^ truncated to [0,1]^d: a kernel uniformly at random, then a truncated draw from it (2009 §6).
  Eigen::VectorXd sample(Rng& rng) const;
  // x ~ G(x; x0, Sigma0) f^(x) / phi (2009 §6.1): kernel i with probability prop. to G(x0; x_i, Sigma0 +
  // Sigma_i), then x ~ G(x; x'_i, Sigma'_i). With constraints, the product is conditioned on them as in §6.2.
  // Same as LocalSampler(*this, sigma0, constraints).draw(rng); use a LocalSampler for many draws.
  Eigen::VectorXd sample_local(const Kernel& sigma0, Rng& rng, const Constraints& constraints = {}) const;
  // x ~ f^(x_1 | x_2) (2009 §6.2): x_2 = the constrained values, kept exactly. Kernel i is picked with
  // probability prop. to its marginal G(x_2; x_i2, Sigma_i22) (the paper writes 1/N, which holds only when
  // all marginals agree), then x_1 ~ G(x_1; x_i1|2, Sigma_i1|2) truncated. Throws ParamError for an index
  // out of range, a repeated index or a value outside [0,1].
  Eigen::VectorXd sample_constrained(const Constraints& constraints, Rng& rng) const;

 private:
  friend class LocalSampler;
  struct Index;
  Eigen::MatrixXd landmarks_;
  KdeOptions options_;
  std::vector<Kernel> kernels_;
  std::vector<Eigen::VectorXd> eigenvalues_;  // each Sigma_i's eigenvalues from below, decreasing
  bool all_diagonal_ = true;
  std::unique_ptr<Index> index_;  // nanoflann k-d tree over landmarks_

  void build_adaptive_kernels();
  double kth_neighbour_distance(const Eigen::VectorXd& x, int k) const;
  void validate_constraints(const Constraints& constraints) const;
};

// The kernel choice of sample_local for one Sigma0 and one set of constraints (2009 §6.1, §6.2), made once
// and reused for many draws around the same x0 (a map refresh draws many). Without constraints the index is
// drawn by exact rejection sampling: proposed with probability prop. to an upper bound u_i >= w_i on its
// weight (log_bound), accepted with probability w_i / u_i. w_i = G(x0; x_i, S0 + S_i) needs a Cholesky of S0
// + S_i; it is computed when kernel i is first proposed and proposes it from then on, so the index has
// exactly the distribution of 2009 §6.1 while kernels whose bound is small are never factored. With
// constraints, or when Sigma0 and every kernel are diagonal, every weight is computed at once (on
// options().threads threads).
class LocalSampler {
 public:
  // Keeps a pointer to density, which must outlive the sampler. Throws ParamError like sample_local for a
  // wrong dimension or bad constraints.
  LocalSampler(const KernelDensity& density, const Kernel& sigma0, const Constraints& constraints = {});
  // Not const: each draw remembers the weights it computed.
  Eigen::VectorXd draw(Rng& rng);
  size_t draw_index(Rng& rng);  // kernel i with probability w_i / sum_j w_j
  // log u_i >= log w_i, up to the same constant as log_weight: log |S0 + S_i| >= sum_k log(mu_k + lambda_ik)
  // with both spectra in decreasing order (Fiedler 1971) or >= d log(|S0|^(1/d) + |S_i|^(1/d)) (Minkowski),
  // and r^T (S0 + S_i)^-1 r >= r^T (S0 + lambda_max(S_i) I)^-1 r for r = x0 - x_i (S_i <= lambda_max I).
  double log_bound(size_t i) const { return log_bounds_[static_cast<Eigen::Index>(i)]; }
  // log w_i of 2009 §6.1 (times the constraint marginal of §6.2), computed on first use.
  double log_weight(size_t i);
  size_t exact_evaluations() const { return exact_; }

 private:
  const KernelDensity* density_;
  Kernel sigma0_;
  Constraints constraints_;
  Eigen::VectorXd log_bounds_;
  Eigen::VectorXd log_weights_;  // NaN until computed
  Eigen::ArrayXd proposal_;      // exp(log w_i or log u_i - reference), the rejection proposal
  double reference_ = 0.0;
  Eigen::MatrixXd buffer_;  // S0 + S_i, factored in place
  size_t exact_ = 0;
};

// x ~ G(x; kernel) conditioned on the constraints (2009 §6.2), the free coordinates truncated to [0,1].
Eigen::VectorXd sample_kernel(const Kernel& kernel, const Constraints& constraints, Rng& rng,
                              const TruncatedMvnOptions& options = {});

// Log-sum-exp with the max shift of 2009 Appendix B; -inf for an empty or all -inf input.
double log_sum_exp(const Eigen::VectorXd& log_values);
// Index drawn with probability exp(log_w_i - max) / sum_j exp(log_w_j - max) (2009 Appendix B).
size_t sample_log_weights(const Eigen::VectorXd& log_weights, Rng& rng);

}  // namespace procspace::kde
