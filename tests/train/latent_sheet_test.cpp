#include "procspace/train/latent_sheet.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "procspace/models/error.hpp"
#include "procspace/train/dissimilarity.hpp"
#include "procspace/train/plot.hpp"

namespace procspace::train {
namespace {

Bundle box_bundle() {
  Bundle b;
  b.architecture.code = 3;
  b.latent_min.resize(3);
  b.latent_min << -1.0f, 0.0f, 0.2f;
  b.latent_max.resize(3);
  b.latent_max << 1.0f, 2.0f, 0.6f;
  return b;
}

TEST(LatentLine, RunsThroughTheCentreFromBoxFaceToBoxFace) {
  const Bundle b = box_bundle();
  // Along axis 0 only: from x = -1 to x = 1 at the centre of the other axes.
  const RowMatrixF axis = latent_line(b, {2.0, 0.0, 0.0}, 5);
  ASSERT_EQ(axis.rows(), 5);
  EXPECT_NEAR(axis(0, 0), -1.0f, 1e-6f);
  EXPECT_NEAR(axis(4, 0), 1.0f, 1e-6f);
  EXPECT_NEAR(axis(2, 0), 0.0f, 1e-6f);
  EXPECT_NEAR(axis(0, 1), 1.0f, 1e-6f);
  EXPECT_NEAR(axis(3, 2), 0.4f, 1e-6f);
  // Figure 10's direction: the ends touch the box (one coordinate on a face), the rest stays inside.
  const RowMatrixF line = latent_line(b, {std::sqrt(.25), std::sqrt(.40), std::sqrt(.35)}, 8);
  bool on_face = false;
  for (Eigen::Index i = 0; i < line.rows(); ++i)
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(line(i, k), b.latent_min(k) - 1e-5f);
      EXPECT_LE(line(i, k), b.latent_max(k) + 1e-5f);
      if (i == 0) on_face |= std::abs(line(i, k) - b.latent_min(k)) < 1e-5f;
    }
  EXPECT_TRUE(on_face);
  // Uniform steps.
  const float step = (line.row(1) - line.row(0)).norm();
  for (Eigen::Index i = 2; i < line.rows(); ++i)
    EXPECT_NEAR((line.row(i) - line.row(i - 1)).norm(), step, 1e-5f);
  EXPECT_THROW(latent_line(b, {0.0, 0.0, 0.0}, 5), Error);
  EXPECT_THROW(latent_line(b, {1.0, 1.0}, 5), Error);
  EXPECT_THROW(latent_line(b, {1.0, 1.0, 1.0}, 1), Error);
}

TEST(LatentSlice, SpansTwoAxesWithTheThirdAtTheCentre) {
  const Bundle b = box_bundle();
  const RowMatrixF s = latent_slice(b, 0, 2, 3);
  ASSERT_EQ(s.rows(), 9);
  EXPECT_NEAR(s(0, 0), -1.0f, 1e-6f);
  EXPECT_NEAR(s(1, 0), 0.0f, 1e-6f);  // axis_u fastest
  EXPECT_NEAR(s(0, 2), 0.2f, 1e-6f);
  EXPECT_NEAR(s(8, 2), 0.6f, 1e-6f);
  for (Eigen::Index i = 0; i < s.rows(); ++i) EXPECT_NEAR(s(i, 1), 1.0f, 1e-6f);
  EXPECT_THROW(latent_slice(b, 0, 0, 3), Error);
  EXPECT_THROW(latent_slice(b, 0, 3, 3), Error);
}

TEST(Dissimilarity, SpreadAndRelativeSmoothnessOnAHandGrid) {
  // 1-D grid of 3 (code 1): values 0, 1, 3. Pairs: 1, 3, 2 -> mean 2. Eq. 7: 2 (1 + 2) = 6 over 4 terms.
  RowMatrixF f(3, 1);
  f << 0, 1, 3;
  const DissimilarityResult r = dissimilarity_of_grid(f, 3, 1);
  EXPECT_NEAR(r.d, 6.0, 1e-9);
  EXPECT_EQ(r.neighbour_terms, 4);
  EXPECT_NEAR(r.spread, 2.0, 1e-9);
  EXPECT_NEAR(r.relative(), 6.0 / 4 / 2.0, 1e-9);
  // Scaling every feature scales D and spread alike: the relative measure does not change.
  const DissimilarityResult scaled = dissimilarity_of_grid(RowMatrixF(10 * f), 3, 1);
  EXPECT_NEAR(scaled.d, 60.0, 1e-6);
  EXPECT_NEAR(scaled.relative(), r.relative(), 1e-9);
  // The terms count matches the eq. 7 sum on a 3-D grid (6 neighbours inside, fewer on the boundary).
  RowMatrixF g = RowMatrixF::Ones(27, 2);
  EXPECT_EQ(dissimilarity_of_grid(g, 3, 3).neighbour_terms, 2 * 3 * 2 * 9);
  EXPECT_NEAR(dissimilarity_of_grid(g, 3, 3).relative(), 0.0, 1e-12);  // one shape everywhere: no spread
}

TEST(Plot, ConcatenatesImagesWithAGap) {
  Image a(4, 3, 3, 10), b(2, 5, 1, 200);
  const Image h = concatenate_images({a, b}, false, 2);
  EXPECT_EQ(h.width, 8);
  EXPECT_EQ(h.height, 5);
  EXPECT_EQ(h.at(0, 0, 1), 10);
  EXPECT_EQ(h.at(4, 0, 0), 255);  // the gap
  EXPECT_EQ(h.at(7, 4, 2), 200);  // gray copied into every channel
  EXPECT_EQ(h.at(0, 4, 0), 255);  // below the shorter image
  const Image v = concatenate_images({a, b}, true, 0);
  EXPECT_EQ(v.width, 4);
  EXPECT_EQ(v.height, 8);
  EXPECT_EQ(v.at(1, 7, 0), 200);
  EXPECT_THROW(concatenate_images({}, false), Error);
}

// A slice sheet shows z_v falling from top to bottom: the last row of points is drawn first.
TEST(LatentSheet, SliceRowsRunFromHighToLowZv) {
  const Bundle b = box_bundle();
  const RowMatrixF latent = latent_slice(b, 0, 1, 3);
  std::vector<Image> tiles;
  for (int i = 0; i < 9; ++i) tiles.push_back(Image(40, 40, 1, uint8_t(20 * i)));
  const Image sheet = compose_latent_sheet(tiles, latent, {"slice", 0, 1, 3});
  // The tiles fill the bottom-right 120x120 of the sheet (the margins hold the labels).
  const int x0 = sheet.width - 120, y0 = sheet.height - 120;
  auto tile_at = [&](int col, int row) { return sheet.at(x0 + col * 40 + 20, y0 + row * 40 + 20, 0); };
  EXPECT_EQ(tile_at(0, 0), 20 * 6);  // top left: lowest z_u, highest z_v
  EXPECT_EQ(tile_at(2, 0), 20 * 8);
  EXPECT_EQ(tile_at(0, 2), 0);  // bottom left: the first point
  const Image line =
      compose_latent_sheet({tiles.begin(), tiles.begin() + 3}, latent.topRows(3), {"line", -1, -1, 3});
  EXPECT_EQ(line.width, 120);
  EXPECT_GT(line.height, 40);
  EXPECT_THROW(compose_latent_sheet({tiles.begin(), tiles.begin() + 2}, latent.topRows(3), {}), Error);
  EXPECT_THROW(compose_latent_sheet({tiles.begin(), tiles.begin() + 3}, latent.topRows(3), {"", 0, 1, 3}),
               Error);  // 3 points are no square slice
}

}  // namespace
}  // namespace procspace::train
