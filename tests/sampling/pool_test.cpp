// The sampler's pool (issue 12): draws from the design prior, or from a landmark KDE, reach the sampler.
#include "procspace/sampling/pool.hpp"

#include <gtest/gtest.h>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

TEST(Pool, PriorDrawsAreTheModelsDraws) {
  const ProceduralModel& m = model("containers");
  const DrawFn draw = make_pool_draw(m, {.prior = Prior::kDesign});
  for (uint64_t seed : {3ull, 99ull}) EXPECT_EQ(draw(seed), m.spec().normalize(m.random(seed)));
  // The uniform pool is the sampler's old draw, bit for bit.
  EXPECT_EQ(make_pool_draw(m, {.prior = Prior::kUniform})(17), unit_params_from_seed(17, m.spec().size()));
}

TEST(Pool, KdeShareOfDrawsComesFromTheLandmarks) {
  const ProceduralModel& m = model("containers");
  PoolSource source;
  source.kde_fraction = 0.5;
  source.landmarks = Eigen::MatrixXd::Constant(3, Eigen::Index(m.spec().size()), 0.5);  // one tight cluster
  source.landmarks.row(1).array() += 0.01;
  source.landmarks.row(2).array() -= 0.01;
  const DrawFn draw = make_pool_draw(m, source);
  size_t near = 0;
  constexpr size_t kN = 400;
  for (uint64_t seed = 0; seed < kN; ++seed) {
    const std::vector<double> x = draw(seed);
    ASSERT_EQ(x, draw(seed));
    double worst = 0.0;
    for (double v : x) worst = std::max(worst, std::abs(v - 0.5));
    near += worst < 0.1;  // a prior draw is never within 0.1 of the centre in all 72 parameters
  }
  EXPECT_NEAR(double(near) / kN, 0.5, 4 * std::sqrt(0.25 / kN));
}

TEST(Pool, BadSourcesAreRefused) {
  const ProceduralModel& m = model("containers");
  EXPECT_THROW(make_pool_draw(m, {.kde_fraction = 0.2}), ValidationError);  // no landmarks
  EXPECT_THROW(make_pool_draw(m, {.kde_fraction = 1.5, .landmarks = Eigen::MatrixXd::Constant(2, 72, 0.5)}),
               ValidationError);
  EXPECT_THROW(make_pool_draw(m, {.kde_fraction = 0.5, .landmarks = Eigen::MatrixXd::Constant(2, 5, 0.5)}),
               ValidationError);
}

TEST(Pool, SamplerKeepsTheDrawnParams) {
  SamplerOptions options;
  options.dimension = 2;
  options.target = 8;
  options.max_iterations = 2;
  options.draw = [](uint64_t seed) { return std::vector<double>{double(seed % 97) / 97.0, 0.25}; };
  const FeatureFn features = [](const std::vector<std::vector<double>>& ps) {
    std::vector<FeatureVector> out;
    for (const auto& p : ps) out.push_back({float(p[0]), float(p[1])});
    return out;
  };
  const FeatureDistanceFn distance = [](const FeatureVector& a, const FeatureVector& b) {
    return double(std::abs(a[0] - b[0]));
  };
  const SamplerResult r = run_ctree_sampler(options, features, distance);
  ASSERT_EQ(r.params.size(), 8u);
  for (size_t i = 0; i < r.params.size(); ++i)
    EXPECT_EQ(r.params[i], options.draw(r.pool_seeds[r.selected[i]]));
  options.draw = [](uint64_t) { return std::vector<double>{0.5}; };  // wrong dimension
  EXPECT_THROW(run_ctree_sampler(options, features, distance), ValidationError);
}

}  // namespace
}  // namespace procspace
