// Four-point quartets, the quartet sampling strategy, and the quartet file format.
#include <gtest/gtest.h>

#include "procspace/models/error.hpp"
#include "procspace/sampling/quartets.hpp"

namespace procspace {
namespace {

// Leaves a, b on one side (x), c, d on the other (y); inner edge x-y of length 2, leaf edges 1.
Eigen::MatrixXf cherry_metric() {
  Eigen::MatrixXf d(4, 4);
  d << 0, 2, 4, 4,  //
      2, 0, 4, 4,   //
      4, 4, 0, 2,   //
      4, 4, 2, 0;
  return d;
}

TEST(Quartets, FourPointPicksTheSmallestSumAndItsMargin) {
  const Eigen::MatrixXf d = cherry_metric();
  for (const auto& order : std::vector<std::array<int, 4>>{{0, 1, 2, 3}, {0, 2, 1, 3}, {3, 1, 0, 2}}) {
    const Quartet q = four_point_quartet(order[0], order[1], order[2], order[3], d);
    const bool ab_together = (std::min(q.a, q.b) == 0 && std::max(q.a, q.b) == 1) ||
                             (std::min(q.a, q.b) == 2 && std::max(q.a, q.b) == 3);
    EXPECT_TRUE(ab_together) << q.a << q.b << "|" << q.c << q.d;
    EXPECT_NEAR(q.weight, (8.0 - 4.0) / 8.0, 1e-6);  // (S_mid - S_min) / S_mid
  }
  Eigen::MatrixXf star = Eigen::MatrixXf::Constant(4, 4, 2.0f);
  star.diagonal().setZero();
  EXPECT_EQ(four_point_quartet(0, 1, 2, 3, star).weight, 0.0);
  EXPECT_TRUE(all_quartets(star).empty());
}

TEST(Quartets, SamplingCountFollowsTheQuota) {
  const int n = 300;
  Eigen::MatrixXf d(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      d(i, j) = float(std::abs(i - j)) + (i == j ? 0.0f : float((i * 7 + j * 7) % 5) * 0.1f);
  QuartetSampling s;
  EXPECT_EQ(quartet_quota(n, s), size_t(std::ceil(12.0 * std::log2(300.0))));
  s.per_taxon = 10;
  const std::vector<Quartet> q = sample_quartets(d, s);
  EXPECT_LE(q.size(), size_t(n) * 10);
  EXPECT_GT(q.size(), size_t(n) * 10 / 2);  // weight-0 ties are rare here
  for (const Quartet& x : q) EXPECT_NO_THROW(x.validate(n));
  // Small n: every quartet.
  EXPECT_EQ(sample_quartets(d.topLeftCorner(8, 8), {}).size(), all_quartets(d.topLeftCorner(8, 8)).size());
}

TEST(Quartets, DistanceMatrixRejectsBadDistances) {
  const Eigen::MatrixXf d = distance_matrix(3, [](size_t i, size_t j) { return double(i + j); });
  EXPECT_FLOAT_EQ(d(2, 1), 3.0f);
  EXPECT_FLOAT_EQ(d(1, 2), 3.0f);
  EXPECT_FLOAT_EQ(d(1, 1), 0.0f);
  EXPECT_THROW(distance_matrix(3, [](size_t, size_t) { return std::nan(""); }), ValidationError);
  EXPECT_THROW(distance_matrix(3, [](size_t, size_t) { return -1.0; }), ValidationError);
}

TEST(QuartetFile, ParsesLabelsCommentsAndWeights) {
  const LabeledQuartets q = parse_quartets("# header\n\nA B C D\n  B  C  E  A 0.25  # trailing\n", "f.txt");
  EXPECT_EQ(q.labels, (std::vector<std::string>{"A", "B", "C", "D", "E"}));
  ASSERT_EQ(q.quartets.size(), 2u);
  EXPECT_EQ(q.quartets[1].a, 1);
  EXPECT_EQ(q.quartets[1].d, 0);
  EXPECT_DOUBLE_EQ(q.quartets[1].weight, 0.25);
  EXPECT_DOUBLE_EQ(q.quartets[0].weight, 1.0);
}

TEST(QuartetFile, ErrorsNameTheLine) {
  const auto message = [](const std::string& text) {
    try {
      parse_quartets(text, "q.txt");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("a b c d\n# ok\na b c\n").rfind("q.txt:3:", 0), 0u) << message("a b c d\n# ok\na b c\n");
  EXPECT_EQ(message("a b c d e f\n").rfind("q.txt:1:", 0), 0u);
  EXPECT_EQ(message("a b c d\na b c d x\n").rfind("q.txt:2:", 0), 0u);
  EXPECT_EQ(message("a b c d -1\n").rfind("q.txt:1:", 0), 0u);
  EXPECT_EQ(message("a b c d nan\n").rfind("q.txt:1:", 0), 0u);
  EXPECT_EQ(message("\n\na b a d\n").rfind("q.txt:3:", 0), 0u);
  EXPECT_NE(message("# nothing\n").find("no quartets"), std::string::npos);
  // Finite but absurd: sums of such weights overflow the solver ("internal error" before issue 16).
  EXPECT_EQ(message("a b c d 1e308\n").rfind("q.txt:1: weight '1e308' is above", 0), 0u)
      << message("a b c d 1e308\n");
  EXPECT_EQ(message("a b c d 1e400\n").rfind("q.txt:1:", 0), 0u);
  EXPECT_NO_THROW(parse_quartets("a b c d 1e9\n"));
  EXPECT_THROW((Quartet{0, 1, 2, 3, 1e308}.validate(4)), ValidationError);
}

}  // namespace
}  // namespace procspace
