#include "procspace/sampling/ctree_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr size_t kMaxSubtrees = 8;

// Colour-blind safe (Wong 2011), as OpenCV's BGR.
const std::vector<cv::Scalar> kPalette{{0, 94, 213},  {178, 114, 0},  {115, 158, 0},  {167, 121, 204},
                                       {0, 159, 230}, {233, 180, 86}, {66, 228, 240}, {40, 50, 160}};

struct Layout {
  std::vector<int> order;          // preorder from the root
  std::vector<int> leaves;         // leaves in drawing order
  std::vector<double> angle;       // per node, radians
  std::vector<double> radius;      // per node, 0 (root) .. 1 (leaves)
  std::vector<size_t> leaf_count;  // per node: leaves below it
  std::vector<int> group;          // per node: its major subtree, -1 above them and in minor subtrees
  std::vector<bool> top;           // per node: not inside a major subtree
};

// Radial cladogram: leaves evenly by angle on the unit circle in the tree's order, an internal node at the
// mean angle of its children and at radius 1 - height / height(root) (height: edges to its deepest leaf).
Layout layout(const CTree& tree) {
  const size_t nodes = tree.node_count();
  Layout l;
  l.angle.assign(nodes, 0.0), l.radius.assign(nodes, 1.0), l.leaf_count.assign(nodes, 0),
      l.group.assign(nodes, -1);
  std::vector<int> stack{tree.root};
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    l.order.push_back(v);
    if (tree.is_leaf(v)) l.leaves.push_back(v);
    for (auto it = tree.children[size_t(v)].rbegin(); it != tree.children[size_t(v)].rend(); ++it)
      stack.push_back(*it);
  }
  for (size_t k = 0; k < l.leaves.size(); ++k)
    l.angle[size_t(l.leaves[k])] = 2 * kPi * (double(k) + 0.5) / double(l.leaves.size()) - kPi / 2;
  std::vector<int> height(nodes, 0);
  for (auto it = l.order.rbegin(); it != l.order.rend(); ++it) {
    const auto& kids = tree.children[size_t(*it)];
    if (kids.empty()) {
      l.leaf_count[size_t(*it)] = 1;
      continue;
    }
    double sum = 0.0;
    for (int c : kids) {
      sum += l.angle[size_t(c)];
      height[size_t(*it)] = std::max(height[size_t(*it)], height[size_t(c)] + 1);
      l.leaf_count[size_t(*it)] += l.leaf_count[size_t(c)];
    }
    l.angle[size_t(*it)] = sum / double(kids.size());
  }
  const double top = std::max(1, height[size_t(tree.root)]);
  for (size_t v = 0; v < nodes; ++v) l.radius[v] = 1.0 - height[v] / top;
  // Major subtrees: split the largest until a split would give more than kMaxSubtrees of at least 1/40 of
  // the leaves; smaller subtrees stay grey.
  const size_t minor = std::max<size_t>(5, tree.n_leaves / 40);
  std::vector<int> groups{tree.root};
  for (;;) {
    auto largest = std::max_element(groups.begin(), groups.end(), [&](int a, int b) {
      return (tree.is_leaf(a) ? 0 : l.leaf_count[size_t(a)]) <
             (tree.is_leaf(b) ? 0 : l.leaf_count[size_t(b)]);
    });
    const int v = *largest;
    size_t after = groups.size() - 1;
    for (int c : tree.children[size_t(v)]) after += l.leaf_count[size_t(c)] >= minor;
    if (tree.is_leaf(v) || after > kMaxSubtrees) break;
    groups.erase(largest);
    for (int c : tree.children[size_t(v)])
      if (l.leaf_count[size_t(c)] >= minor) groups.push_back(c);
  }
  std::sort(groups.begin(), groups.end(),
            [&](int a, int b) { return l.angle[size_t(a)] < l.angle[size_t(b)]; });
  for (size_t g = 0; g < groups.size(); ++g) l.group[size_t(groups[g])] = int(g);
  l.top.assign(nodes, true);
  for (int v : l.order)
    if (l.group[size_t(v)] >= 0 || (tree.parent[size_t(v)] >= 0 && !l.top[size_t(tree.parent[size_t(v)])]))
      l.top[size_t(v)] = false;
  // Below a major subtree's root its colour; everything else (the top and the minor subtrees) grey.
  for (int v : l.order)
    if (l.group[size_t(v)] < 0 && tree.parent[size_t(v)] >= 0 && !l.top[size_t(tree.parent[size_t(v)])])
      l.group[size_t(v)] = l.group[size_t(tree.parent[size_t(v)])];
  return l;
}

cv::Scalar colour_of(int group) {
  return group < 0 ? cv::Scalar(110, 110, 110) : kPalette[size_t(group) % kPalette.size()];
}

// Box-filtered resize of `src` into the box x box square at (x0, y0), framed in `frame`.
void paste(cv::Mat& canvas, const Image& src, int x0, int y0, int box, const cv::Scalar& frame) {
  cv::Mat m(src.height, src.width, src.channels == 3 ? CV_8UC3 : CV_8UC1,
            const_cast<uint8_t*>(src.pixels.data()));
  cv::Mat rgb;
  if (src.channels == 1)
    cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
  else
    rgb = m.clone();
  cv::Mat scaled;
  cv::resize(rgb, scaled, cv::Size(box, box), 0, 0, cv::INTER_AREA);
  const cv::Rect r = cv::Rect(x0, y0, box, box) & cv::Rect(0, 0, canvas.cols, canvas.rows);
  if (r.empty()) return;
  scaled(cv::Rect(r.x - x0, r.y - y0, r.width, r.height)).copyTo(canvas(r));
  cv::rectangle(canvas, r, frame, 2, cv::LINE_AA);
}

}  // namespace

Image plot_ctree(const CTree& tree, const std::vector<bool>& selected, int size) {
  return plot_ctree(tree, selected, {}, 0, size);
}

Image plot_ctree(const CTree& tree, const std::vector<bool>& selected, const LeafThumbnailFn& thumbnail,
                 size_t thumbnails, int size) {
  tree.validate();
  if (size < 64) throw ValidationError(fmt::format("plot size {} is below 64 pixels", size));
  if (!selected.empty() && selected.size() != tree.n_leaves)
    throw ValidationError(fmt::format("{} selection flags for {} leaves", selected.size(), tree.n_leaves));
  const Layout l = layout(tree);
  const bool with_thumbnails = thumbnail && thumbnails > 0;
  const int box = std::max(16, size / 13);
  const double centre = size / 2.0, radius = with_thumbnails ? size * 0.5 - 1.45 * box : size * 0.44;
  const double stroke = std::max(1.0, size / 900.0);
  // RGB canvas; colours below are given as RGB too (the Mat is never shown by OpenCV).
  cv::Mat canvas(size, size, CV_8UC3, cv::Scalar(255, 255, 255));
  auto rgb = [](const cv::Scalar& bgr) { return cv::Scalar(bgr[2], bgr[1], bgr[0]); };
  auto point = [&](double a, double r) {
    return cv::Point2d(centre + radius * r * std::cos(a), centre + radius * r * std::sin(a));
  };
  constexpr int kShift = 4;  // sub-pixel coordinates for OpenCV's anti-aliased drawing
  auto fixed = [](const cv::Point2d& p) {
    return cv::Point(int(std::lround(p.x * 16)), int(std::lround(p.y * 16)));
  };
  // Edges: an arc at the parent's radius over its children's angles, a radial segment out to each child.
  for (int v : l.order) {
    const auto& kids = tree.children[size_t(v)];
    if (kids.empty()) continue;
    double lo = l.angle[size_t(kids.front())], hi = lo;
    for (int c : kids) {
      lo = std::min(lo, l.angle[size_t(c)]), hi = std::max(hi, l.angle[size_t(c)]);
      const cv::Scalar colour = rgb(colour_of(l.group[size_t(c)]));
      cv::line(canvas, fixed(point(l.angle[size_t(c)], l.radius[size_t(v)])),
               fixed(point(l.angle[size_t(c)], l.radius[size_t(c)])), colour, int(stroke), cv::LINE_AA,
               kShift);
    }
    const double r = radius * l.radius[size_t(v)];
    if (r > 0.5)
      cv::ellipse(canvas, fixed({centre, centre}), cv::Size(int(r * 16), int(r * 16)), 0, lo * 180 / kPi,
                  hi * 180 / kPi, rgb(colour_of(l.group[size_t(v)])), int(stroke), cv::LINE_AA, kShift);
  }
  // Leaves: selected ones as dark ticks just outside the circle, the others as light ticks.
  for (int leaf : l.leaves) {
    const bool chosen = !selected.empty() && selected[size_t(leaf)];
    const double a = l.angle[size_t(leaf)];
    cv::line(canvas, fixed(point(a, 1.01)), fixed(point(a, chosen ? 1.06 : 1.03)),
             chosen ? cv::Scalar(20, 20, 20) : cv::Scalar(190, 190, 190), int(stroke), cv::LINE_AA, kShift);
  }
  cv::circle(canvas, fixed({centre, centre}), int(4 * stroke * 16), cv::Scalar(20, 20, 20), cv::FILLED,
             cv::LINE_AA, kShift);
  const double font = std::max(0.35, size / 2400.0);
  size_t n_selected = 0;
  for (bool s : selected) n_selected += s;
  cv::putText(canvas, fmt::format("{} leaves, {} selected (dark ticks)", tree.n_leaves, n_selected),
              cv::Point(int(size * 0.015), int(size * 0.025 + 10 * font)), cv::FONT_HERSHEY_SIMPLEX, font,
              cv::Scalar(40, 40, 40), std::max(1, int(font * 1.6)), cv::LINE_AA);
  if (with_thumbnails) {
    // A few shapes per major subtree, selected leaves preferred, spread evenly over the subtree's leaves.
    const int groups = 1 + *std::max_element(l.group.begin(), l.group.end());
    std::vector<std::vector<int>> members(size_t(std::max(1, groups)));
    for (int leaf : l.leaves)
      if (l.group[size_t(leaf)] >= 0 || groups == 0)
        members[size_t(std::max(0, l.group[size_t(leaf)]))].push_back(leaf);
    std::vector<std::pair<double, int>> picks;  // (angle, leaf)
    // Shares proportional to the subtrees' sizes (largest remainder), at least one each while they last.
    size_t in_groups = 0;
    for (const auto& m : members) in_groups += m.size();
    const size_t total = std::min(thumbnails, in_groups);
    std::vector<size_t> share(members.size(), 0);
    std::vector<std::pair<double, size_t>> remainder;
    size_t dealt = 0;
    for (size_t g = 0; g < members.size(); ++g) {
      const double exact = double(total) * double(members[g].size()) / double(std::max<size_t>(1, in_groups));
      share[g] =
          std::min(members[g].size(), std::max<size_t>(total >= members.size() ? 1 : 0, size_t(exact)));
      dealt += share[g];
      remainder.emplace_back(exact - double(size_t(exact)), g);
    }
    std::sort(remainder.rbegin(), remainder.rend());
    for (size_t i = 0; dealt < total && i < 4 * members.size(); ++i) {
      const size_t g = remainder[i % members.size()].second;
      if (share[g] < members[g].size()) ++share[g], ++dealt;
    }
    while (dealt > total)  // the minimum of one each overshot: take from the largest shares
      --*std::max_element(share.begin(), share.end()), --dealt;
    std::vector<bool> taken(tree.node_count(), false);
    for (size_t g = 0; g < members.size(); ++g) {
      const std::vector<int>& m = members[g];
      const size_t window = std::max<size_t>(6, m.size() / std::max<size_t>(1, share[g]));
      for (size_t k = 0; k < share[g]; ++k) {
        const size_t slot = (2 * k + 1) * m.size() / (2 * share[g]);
        int pick = -1;
        for (size_t step = 0; step < m.size(); ++step) {
          const int leaf = m[(slot + step) % m.size()];
          if (taken[size_t(leaf)]) continue;
          if (pick < 0) pick = leaf;  // the first free leaf, unless a selected one is near
          if (!selected.empty() && selected[size_t(leaf)]) {
            if (step < window) pick = leaf;
            break;
          }
          if (selected.empty() || step >= window) break;
        }
        taken[size_t(pick)] = true;
        picks.emplace_back(l.angle[size_t(pick)], pick);
      }
    }
    std::sort(picks.begin(), picks.end());
    // Thumbnail angles: at their leaves, pushed apart until neighbours are a box and a bit apart.
    const double ring = radius + 0.95 * box,
                 gap = std::min(2 * kPi / double(picks.size()), 1.15 * box / ring);
    std::vector<double> at;
    for (const auto& p : picks) at.push_back(p.first);
    for (int pass = 0; pass < 200; ++pass) {
      bool moved = false;
      for (size_t k = 0; k < at.size(); ++k) {
        const size_t next = (k + 1) % at.size();
        double d = at[next] - at[k];
        if (next == 0) d += 2 * kPi;
        if (at.size() > 1 && d < gap - 1e-9) {
          const double push = (gap - d) / 2;
          at[k] -= push, at[next] += push, moved = true;
        }
      }
      if (!moved) break;
    }
    for (size_t k = 0; k < picks.size(); ++k) {
      const int leaf = picks[k].second;
      const Image thumb = thumbnail(size_t(leaf));
      if (thumb.empty() || (thumb.channels != 1 && thumb.channels != 3))
        throw ValidationError(
            fmt::format("thumbnail of leaf {} is empty or has {} channels", leaf, thumb.channels));
      const cv::Scalar colour = rgb(colour_of(l.group[size_t(leaf)]));
      const cv::Point2d t(centre + ring * std::cos(at[k]), centre + ring * std::sin(at[k]));
      cv::line(canvas, fixed(point(picks[k].first, 1.07)), fixed(t), colour, 1, cv::LINE_AA, kShift);
      paste(canvas, thumb, int(t.x) - box / 2, int(t.y) - box / 2, box, colour);
    }
  }
  Image out(size, size, 3);
  std::copy_n(canvas.ptr<uint8_t>(0), out.pixels.size(), out.pixels.data());
  return out;
}

}  // namespace procspace
