#include "procspace/train/latent_navigator.hpp"

#include <gtest/gtest.h>

#include "common/test_vectors.hpp"

#include <random>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

LatentBox test_box() {
  return {vec3(-1.0f, -0.5f, 0.0f), vec3(1.0f, 0.5f, 2.0f)};
}

TEST(LatentNavigator, StartsAtTheCentre) {
  LatentNavigator nav(test_box());
  EXPECT_NEAR(nav.current()[0], 0.0f, 1e-6f);
  EXPECT_NEAR(nav.current()[2], 1.0f, 1e-6f);
  EXPECT_DOUBLE_EQ(nav.step(), LatentNavigator::kDefaultStep);
}

TEST(LatentNavigator, NextIsOneStepOfTheAxisExtent) {
  LatentNavigator nav(test_box());
  nav.set_step(0.25);
  const Eigen::VectorXf n = nav.next({1, -1});
  EXPECT_NEAR(n[1], -0.25f, 1e-6f);  // extent 1, step 0.25
  EXPECT_NEAR(n[0], nav.current()[0], 1e-6f);
  EXPECT_NEAR(n[2], nav.current()[2], 1e-6f);
}

TEST(LatentNavigator, LastIsTheBoxEdge) {
  LatentNavigator nav(test_box());
  EXPECT_NEAR(nav.last({2, 1})[2], 2.0f, 1e-6f);
  EXPECT_NEAR(nav.last({0, -1})[0], -1.0f, 1e-6f);
}

TEST(LatentNavigator, RandomMovesStayInTheBox) {
  LatentNavigator nav(test_box());
  nav.set_step(0.3);
  std::mt19937 rng(11);
  int stuck = 0;
  for (int i = 0; i < 2000; ++i) {
    const Move m{int(rng() % 3), (rng() % 2) ? 1 : -1};
    if (!nav.apply(m)) ++stuck;
    ASSERT_TRUE(nav.box().contains(nav.current())) << "after move " << i;
    ASSERT_TRUE(nav.box().contains(nav.next(m)));
  }
  EXPECT_GT(stuck, 0);  // some moves hit an edge and did not change the point
}

TEST(LatentNavigator, RepeatedMovesReachTheEdgeAndStop) {
  LatentNavigator nav(test_box());
  for (int i = 0; i < 20; ++i) nav.apply({0, 1});
  EXPECT_NEAR(nav.current()[0], 1.0f, 1e-6f);
  EXPECT_FALSE(nav.apply({0, 1}));
  EXPECT_EQ(nav.next({0, 1}), nav.last({0, 1}));
}

TEST(LatentNavigator, SetCurrentClampsAndRejectsBadInput) {
  LatentNavigator nav(test_box());
  nav.set_current(vec3(5.0f, -5.0f, 1.0f));
  EXPECT_EQ(nav.current(), Eigen::VectorXf(vec3(1.0f, -0.5f, 1.0f)));
  EXPECT_THROW(nav.set_current(Eigen::VectorXf::Zero(2)), Error);
  EXPECT_THROW(nav.set_current(vec3(NAN, 0, 0)), Error);
  EXPECT_THROW(nav.set_step(0.0), Error);
  EXPECT_THROW(nav.set_step(1.5), Error);
  EXPECT_THROW(nav.next({3, 1}), Error);
  EXPECT_THROW(nav.next({0, 0}), Error);
}

TEST(LatentBox, ValidateNamesTheProblem) {
  EXPECT_THROW(LatentNavigator(LatentBox{vec3(1, 0, 0), vec3(0, 1, 1)}), ValidationError);
  EXPECT_THROW(LatentNavigator(LatentBox{vec3(0, 0, 0), Eigen::VectorXf::Ones(2)}), ValidationError);
  try {
    LatentBox{vec3(0, 3, 0), vec3(1, 1, 1)}.validate();
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("axis 1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace procspace::train
