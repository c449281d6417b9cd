// C-tree: center rooting, d_i / s_i / P_i of eq. 1 on hand-built trees, weighted subsampling, Newick.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <set>
#include <string>

#include "common/random_trees.hpp"
#include "common/robinson_foulds.hpp"
#include "procspace/models/error.hpp"
#include "procspace/sampling/ctree.hpp"
#include "procspace/sampling/ctree_plot.hpp"

namespace procspace {
namespace {

size_t leaf_named(const CTree& t, const std::string& label) {
  return size_t(std::find(t.labels.begin(), t.labels.end(), label) - t.labels.begin());
}

TEST(CTree, DepthsTwoRingsAndProbabilitiesOnAHandBuiltTree) {
  // Root r: a, b, X; X: c, Y; Y: d, e.
  const CTree t = parse_newick("(a,b,(c,(d,e)));");
  const std::vector<int> d = leaf_depths(t), s = two_ring_counts(t);
  const std::vector<int> want_d = {1, 1, 2, 3, 3}, want_s = {3, 3, 5, 3, 3};
  for (size_t k = 0; k < 5; ++k) {
    const size_t i = leaf_named(t, std::string(1, char('a' + k)));
    EXPECT_EQ(d[i], want_d[k]) << char('a' + k);
    EXPECT_EQ(s[i], want_s[k]) << char('a' + k);
  }
  const std::vector<double> p = selection_probabilities(t);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
  const double total = 1.0 / 3 + 1.0 / 3 + 1.0 / 10 + 1.0 / 9 + 1.0 / 9;  // eq. 1 denominator
  EXPECT_NEAR(p[leaf_named(t, "a")], (1.0 / 3) / total, 1e-12);
  EXPECT_NEAR(p[leaf_named(t, "c")], (1.0 / 10) / total, 1e-12);
  EXPECT_GT(p[leaf_named(t, "a")], p[leaf_named(t, "d")]);  // shallow beats deep
}

TEST(CTree, SmallSiblingGroupsAreFavoured) {
  const CTree t = parse_newick("((a,b,c,d),(e,f));");  // all leaves at depth 2
  const std::vector<int> s = two_ring_counts(t);
  EXPECT_EQ(s[leaf_named(t, "a")], 4);
  EXPECT_EQ(s[leaf_named(t, "e")], 2);
  const std::vector<double> p = selection_probabilities(t);
  EXPECT_NEAR(p[leaf_named(t, "e")] / p[leaf_named(t, "a")], 2.0, 1e-12);
  EXPECT_NEAR(std::accumulate(p.begin(), p.end(), 0.0), 1.0, 1e-12);
}

TEST(CTree, RootIsTheCenter) {
  // Caterpillar: internal path 6-7-8-9; leaves 0, 1 on 6; 2 on 7; 3 on 8; 4, 5 on 9.
  UnrootedTree u{6, {{6}, {6}, {7}, {8}, {9}, {9}, {0, 1, 7}, {2, 6, 8}, {3, 7, 9}, {4, 5, 8}}};
  const CTree t = root_at_center(u);
  ASSERT_NO_THROW(t.validate());
  // Diameter 0..4 has 5 edges; centers are nodes 7 and 8 (eccentricity 3).
  EXPECT_TRUE(t.root == 7 || t.root == 8) << t.root;
  const std::vector<int> d = leaf_depths(t);
  EXPECT_EQ(*std::max_element(d.begin(), d.end()), 3);
}

TEST(CTree, RandomTreesRootWithMinimalEccentricity) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const test::RandomTree r = test::random_binary_tree(40, seed);
    const CTree t = root_at_center(UnrootedTree{40, r.adjacency});
    const std::vector<int> d = leaf_depths(t);
    const int ecc = *std::max_element(d.begin(), d.end());
    // No node has a smaller maximum leaf distance (BFS from every internal node).
    for (size_t v = 40; v < r.adjacency.size(); ++v) {
      std::vector<int> dist(r.adjacency.size(), -1), queue{int(v)};
      dist[v] = 0;
      for (size_t h = 0; h < queue.size(); ++h)
        for (int u : r.adjacency[size_t(queue[h])])
          if (dist[size_t(u)] < 0) dist[size_t(u)] = dist[size_t(queue[h])] + 1, queue.push_back(u);
      EXPECT_GE(*std::max_element(dist.begin(), dist.begin() + 40), ecc);
    }
  }
}

TEST(CTree, NewickRoundTrip) {
  const test::RandomTree r = test::random_binary_tree(25, 3);
  const CTree t = root_at_center(UnrootedTree{25, r.adjacency});
  const std::string text = to_newick(t);
  const CTree back = parse_newick(text);
  EXPECT_EQ(to_newick(back), text);
  // Parsed leaves are numbered by appearance: map them back to their labels (the original leaf ids).
  const UnrootedTree u = to_unrooted(back);
  std::vector<int> id(u.adjacency.size());
  std::iota(id.begin(), id.end(), 0);
  for (size_t i = 0; i < 25; ++i) id[i] = std::stoi(back.labels[i]);
  test::Adjacency relabelled(u.adjacency.size());
  for (size_t v = 0; v < u.adjacency.size(); ++v)
    for (int w : u.adjacency[v]) relabelled[size_t(id[v])].push_back(id[size_t(w)]);
  EXPECT_EQ(test::robinson_foulds(relabelled, r.adjacency, 25), 0u);
  // Quoted labels, branch lengths and internal labels.
  const CTree q = parse_newick(" ('a b':0.5, 'it''s' , (c:1e-3,d)inner:2);\n");
  EXPECT_EQ(q.labels, (std::vector<std::string>{"a b", "it's", "c", "d"}));
  EXPECT_EQ(to_newick(q), "('a b','it''s',(c,d));");
}

// Found by tests/fuzz/fuzz_newick: a label starting with a form feed was written unquoted and read back
// without it.
TEST(CTree, NewickQuotesEveryBlank) {
  const CTree t = parse_newick("(('\f0','a\vb'),c);");
  EXPECT_EQ(t.labels, (std::vector<std::string>{"\f0", "a\vb", "c"}));
  EXPECT_EQ(to_newick(t), "(('\f0','a\vb'),c);");
  EXPECT_EQ(parse_newick(to_newick(t)).labels, t.labels);
}

TEST(CTree, NewickErrorsNamePosition) {
  for (const char* bad :
       {"(a,b", "(a,b);x", "(a,,b);", "(a,b));", "(a,a);", "((a),b);", "a;", "(a:,b);", ""}) {
    EXPECT_THROW(parse_newick(bad), FormatError) << bad;
  }
  try {
    parse_newick("(a,,b);");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("character 4"), std::string::npos) << e.what();
  }
}

TEST(CTree, WeightedSampleIsDistinctAndFollowsWeights) {
  std::mt19937_64 rng(5);
  std::vector<double> w = {10, 1, 1, 1, 1, 0};
  int first = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const std::vector<size_t> pick = weighted_sample(w, 1, rng);
    first += pick[0] == 0;
    EXPECT_NE(pick[0], 5u);
  }
  EXPECT_GT(first, 400 * 0.6);  // expectation 10/14 = 0.71
  const std::vector<size_t> all = weighted_sample(w, 5, rng);
  EXPECT_EQ(all, (std::vector<size_t>{0, 1, 2, 3, 4}));
  EXPECT_THROW(weighted_sample(w, 6, rng), ValidationError);
}

TEST(CTree, BuildFromDistancesRecoversATreeMetric) {
  const test::RandomTree r = test::random_binary_tree(50, 9);
  const CTreeBuild build = build_ctree(test::tree_metric_matrix(r));
  EXPECT_GT(build.quartet_count, 0u);
  EXPECT_EQ(test::robinson_foulds(to_unrooted(build.tree).adjacency, r.adjacency, 50), 0u);
}

// Thumbnails: the requested count is drawn (distinct leaves, selected ones preferred), each pasted whole.
TEST(CTreePlot, ThumbnailsArePastedAtSelectedLeaves) {
  const test::RandomTree r = test::random_binary_tree(60, 2);
  const CTree tree = root_at_center(UnrootedTree{60, r.adjacency});
  std::vector<bool> selected(60, false);
  for (size_t i = 0; i < 60; i += 2) selected[i] = true;
  std::set<size_t> asked;
  const LeafThumbnailFn green = [&](size_t leaf) {
    asked.insert(leaf);
    Image t(8, 8, 3, 0);
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) t.at(x, y, 1) = 200;
    return t;
  };
  const Image plain = plot_ctree(tree, selected, 512);
  const Image image = plot_ctree(tree, selected, green, 10, 512);
  EXPECT_EQ(asked.size(), 10u);
  size_t on_selected = 0;
  for (size_t leaf : asked) on_selected += selected[leaf];
  EXPECT_GE(on_selected, 9u);  // a slot keeps its own leaf only when none of the next 6 is selected
  const auto green_pixels = [](const Image& im) {
    size_t count = 0;
    for (int y = 0; y < im.height; ++y)
      for (int x = 0; x < im.width; ++x)
        count += im.at(x, y, 0) == 0 && im.at(x, y, 1) == 200 && im.at(x, y, 2) == 0;
    return count;
  };
  const size_t box = 512 / 13, inside = box - 6;  // the thumbnail side, and inside its frame
  EXPECT_EQ(green_pixels(plain), 0u);
  EXPECT_GE(green_pixels(image), 8 * inside * inside);  // boxes may overlap a little
  EXPECT_LE(green_pixels(image), 10 * box * box);
  EXPECT_THROW(plot_ctree(
                   tree, selected, [](size_t) { return Image(); }, 3, 512),
               ValidationError);
}

// Distances along a continuum are not a tree: quartets of points on a line are all ab|cd in order, and their
// tree is a caterpillar (every internal node touches a leaf), the deepest possible C-tree.
TEST(CTree, PointsOnALineGiveACaterpillar) {
  constexpr int kN = 40;
  Eigen::MatrixXf m(kN, kN);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) m(i, j) = std::abs(std::sqrt(float(i) + 1.0f) - std::sqrt(float(j) + 1.0f));
  const UnrootedTree tree = to_unrooted(build_ctree(m).tree);
  for (size_t v = kN; v < tree.adjacency.size(); ++v) {
    int internal = 0;
    for (int u : tree.adjacency[v]) internal += u >= kN;
    EXPECT_LE(internal, 2) << "internal node " << v << " branches: not a caterpillar";
  }
  const std::vector<int> depth = leaf_depths(root_at_center(tree));
  EXPECT_GE(*std::max_element(depth.begin(), depth.end()), kN / 2 - 1);
}

}  // namespace
}  // namespace procspace
