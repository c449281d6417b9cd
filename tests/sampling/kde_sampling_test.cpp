// Sampling from the KDE baseline (Talton et al. 2009 §6): global, local around x0, constrained, in [0,1]^d.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>

#include "procspace/models/error.hpp"
#include "procspace/sampling/kde/density.hpp"

namespace procspace::kde {
namespace {

// Landmarks in 8-D with several parameters at the bounds 0 and 1, as presets often are.
Eigen::MatrixXd boundary_points(int n, uint64_t seed) {
  Rng rng(seed);
  Eigen::MatrixXd x(n, 8);
  for (int i = 0; i < n; ++i)
    for (int s = 0; s < 8; ++s) x(i, s) = s < 3 ? static_cast<double>((i + s) % 2) : uniform01(rng);
  return x;
}

bool in_unit_box(const Eigen::VectorXd& x) {
  return (x.array() >= 0.0).all() && (x.array() <= 1.0).all();
}

TEST(KdeSampling, EverySchemeStaysInTheUnitBox) {
  for (bool diagonal : {false, true}) {
    KdeOptions o;
    o.diagonal = diagonal;
    const KernelDensity f(boundary_points(40, 1), o);
    Rng rng(7);
    const Kernel s0 = f.local_kernel(f.landmarks().row(0).transpose(), 1.0);
    for (int i = 0; i < 300; ++i) {
      ASSERT_TRUE(in_unit_box(f.sample(rng)));
      ASSERT_TRUE(in_unit_box(f.sample_local(s0, rng)));
      ASSERT_TRUE(in_unit_box(f.sample_constrained({{4, 0.9}}, rng)));
    }
  }
}

TEST(KdeSampling, DeterministicGivenASeed) {
  const KernelDensity f(boundary_points(30, 2), {});
  Rng a(99), b(99);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(f.sample(a), f.sample(b));
}

TEST(KdeSampling, LocalSamplesConcentrateNearX0) {
  Rng data_rng(3);
  Eigen::MatrixXd x(200, 5);
  for (int i = 0; i < 200; ++i)
    for (int s = 0; s < 5; ++s) x(i, s) = uniform01(data_rng);
  const KernelDensity f(x, {});
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(5, 0.3);
  Rng rng(4);
  auto mean_distance = [&](auto draw) {
    double sum = 0.0;
    for (int i = 0; i < 400; ++i) sum += (draw() - x0).norm();
    return sum / 400.0;
  };
  const double global = mean_distance([&] { return f.sample(rng); });
  const Kernel wide = f.local_kernel(x0, 1.0);
  const Kernel narrow = f.local_kernel(x0, 0.05);
  const double local_wide = mean_distance([&] { return f.sample_local(wide, rng); });
  const double local_narrow = mean_distance([&] { return f.sample_local(narrow, rng); });
  EXPECT_LT(local_wide, 0.8 * global);
  EXPECT_LT(local_narrow, 0.8 * local_wide);
  EXPECT_LT(narrow.variances.sum(), wide.variances.sum());  // alpha scales Sigma_0's variation
}

TEST(KdeSampling, ConstrainedSamplesKeepFixedParametersAndFollowCorrelation) {
  // Landmarks on the diagonal y = x in 3-D (z free): fixing x = 0.8 must pull y toward 0.8.
  Rng data_rng(5);
  Eigen::MatrixXd x(150, 3);
  for (int i = 0; i < 150; ++i) {
    const double t = 0.05 + 0.9 * uniform01(data_rng);
    x.row(i) << t, std::clamp(t + 0.01 * standard_normal(data_rng), 0.0, 1.0), uniform01(data_rng);
  }
  const KernelDensity f(x, {});
  Rng rng(6);
  double sum_y = 0.0;
  for (int i = 0; i < 300; ++i) {
    const Eigen::VectorXd s = f.sample_constrained({{0, 0.8}}, rng);
    ASSERT_EQ(s[0], 0.8);
    ASSERT_TRUE(in_unit_box(s));
    sum_y += s[1];
  }
  EXPECT_NEAR(sum_y / 300.0, 0.8, 0.03);
  // Local and constrained together keep the constraint too.
  const Kernel s0 = f.local_kernel(Eigen::Vector3d(0.8, 0.8, 0.5), 1.0);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(f.sample_local(s0, rng, {{2, 0.25}})[2], 0.25);
  EXPECT_THROW(f.sample_constrained({{3, 0.5}}, rng), Error);
  EXPECT_THROW(f.sample_constrained({{0, 0.5}, {0, 0.6}}, rng), Error);
  EXPECT_THROW(f.sample_constrained({{1, 1.5}}, rng), Error);
}

TEST(KdeSampling, LocalWeightsSurviveFarX0) {
  const KernelDensity f(boundary_points(100, 8), {});
  Kernel s0 =
      make_diagonal_kernel(Eigen::VectorXd::Constant(8, 0.5), Eigen::VectorXd::Constant(8, 1e-8), 1e-9);
  s0.mean[5] = 50.0;  // every G(x0; x_i, S0 + S_i) underflows; Appendix B keeps the choice well defined
  Rng rng(1);
  EXPECT_TRUE(in_unit_box(f.sample_local(s0, rng)));
}

}  // namespace
}  // namespace procspace::kde
