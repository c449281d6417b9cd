#include "procspace/train/dissimilarity.hpp"

#include <gtest/gtest.h>

#include "procspace/models/error.hpp"

namespace procspace::train {
namespace {

TEST(Dissimilarity, EquationSevenOnAHandGrid) {
  // 2x2 grid (code 2), index = x + 2 y; features are 1-D values 0, 1, 3, 7.
  RowMatrixF f(4, 1);
  f << 0, 1, 3, 7;
  // Axis-0 pairs (0,1) and (2,3): |1| + |4|; axis-1 pairs (0,2) and (1,3): |3| + |6|; each counted twice.
  EXPECT_NEAR(cumulative_dissimilarity(f, 2, 2), 2.0 * (1 + 4 + 3 + 6), 1e-9);
  // Euclidean norm of the feature difference.
  RowMatrixF g(2, 2);
  g << 0, 0, 3, 4;
  EXPECT_NEAR(cumulative_dissimilarity(g, 2, 1), 10.0, 1e-9);
  EXPECT_THROW(cumulative_dissimilarity(g, 3, 1), Error);
}

TEST(Dissimilarity, GridSpansTheLatentBox) {
  Bundle b;
  b.architecture.code = 3;
  b.latent_min.resize(3);
  b.latent_min << -1.0f, 0.0f, 0.5f;
  b.latent_max.resize(3);
  b.latent_max << 1.0f, 2.0f, 0.5f;
  const RowMatrixF grid = latent_grid(b, 3);
  ASSERT_EQ(grid.rows(), 27);
  EXPECT_FLOAT_EQ(grid(0, 0), -1.0f);
  EXPECT_FLOAT_EQ(grid(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(grid(3, 1), 1.0f);
  EXPECT_FLOAT_EQ(grid(26, 0), 1.0f);
  EXPECT_FLOAT_EQ(grid(26, 1), 2.0f);
  EXPECT_FLOAT_EQ(grid(26, 2), 0.5f);
  EXPECT_THROW(latent_grid(b, 1), Error);
}

}  // namespace
}  // namespace procspace::train
