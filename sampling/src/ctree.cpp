#include "procspace/sampling/ctree.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <set>
#include <string_view>

#include "procspace/models/error.hpp"

namespace procspace {

void CTree::validate() const {
  const size_t nodes = parent.size();
  if (children.size() != nodes) throw ValidationError("C-tree parent and children sizes differ");
  if (nodes <= n_leaves)
    throw ValidationError(fmt::format("C-tree has {} nodes for {} leaves", nodes, n_leaves));
  if (root < int(n_leaves) || root >= int(nodes))
    throw ValidationError(fmt::format("C-tree root {} is not internal", root));
  if (labels.size() != n_leaves)
    throw ValidationError(fmt::format("C-tree has {} labels for {} leaves", labels.size(), n_leaves));
  std::set<std::string> seen_labels;
  for (const std::string& label : labels) {
    if (label.empty()) throw ValidationError("C-tree has an empty leaf label");
    if (!seen_labels.insert(label).second)
      throw ValidationError(fmt::format("C-tree repeats leaf label '{}'", label));
  }
  for (size_t v = 0; v < nodes; ++v) {
    if ((parent[v] < 0) != (int(v) == root))
      throw ValidationError(fmt::format("C-tree node {} has bad parent", v));
    if (is_leaf(int(v)) && !children[v].empty())
      throw ValidationError(fmt::format("C-tree leaf {} has children", v));
    if (!is_leaf(int(v)) && children[v].size() < 2 && n_leaves > 1)
      throw ValidationError(fmt::format("C-tree internal node {} has {} child(ren)", v, children[v].size()));
    for (int c : children[v])
      if (c < 0 || size_t(c) >= nodes || parent[size_t(c)] != int(v))
        throw ValidationError(fmt::format("C-tree child {} of node {} disagrees with its parent", c, v));
  }
  // Every node reachable from the root once.
  std::vector<char> seen(nodes, 0);
  std::vector<int> stack{root};
  size_t reached = 0;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (seen[size_t(v)]++) throw ValidationError("C-tree has a cycle");
    ++reached;
    for (int c : children[size_t(v)]) stack.push_back(c);
  }
  if (reached != nodes) throw ValidationError(fmt::format("C-tree reaches {} of {} nodes", reached, nodes));
}

namespace {

// BFS distances (edges) and parents from `from`.
std::pair<std::vector<int>, std::vector<int>> bfs(const std::vector<std::vector<int>>& adj, int from) {
  std::vector<int> dist(adj.size(), -1), parent(adj.size(), -1);
  std::vector<int> queue{from};
  dist[size_t(from)] = 0;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    for (int u : adj[size_t(v)])
      if (dist[size_t(u)] < 0)
        dist[size_t(u)] = dist[size_t(v)] + 1, parent[size_t(u)] = v, queue.push_back(u);
  }
  return {dist, parent};
}

CTree rooted_at(const std::vector<std::vector<int>>& adj, size_t n_leaves, int root,
                std::vector<std::string> labels) {
  CTree tree;
  tree.n_leaves = n_leaves;
  tree.root = root;
  tree.parent.assign(adj.size(), -1);
  tree.children.assign(adj.size(), {});
  tree.labels = std::move(labels);
  std::vector<int> stack{root};
  std::vector<char> seen(adj.size(), 0);
  seen[size_t(root)] = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int u : adj[size_t(v)])
      if (!seen[size_t(u)]) {
        seen[size_t(u)] = 1;
        tree.parent[size_t(u)] = v;
        tree.children[size_t(v)].push_back(u);
        stack.push_back(u);
      }
  }
  for (auto& c : tree.children) std::sort(c.begin(), c.end());
  return tree;
}

}  // namespace

CTree root_at_center(const UnrootedTree& tree, std::vector<std::string> labels) {
  tree.validate(false);
  const size_t n = tree.n_leaves;
  if (labels.empty())
    for (size_t i = 0; i < n; ++i) labels.push_back(std::to_string(i));
  if (labels.size() != n) throw ValidationError(fmt::format("{} labels for {} leaves", labels.size(), n));
  if (n == 0) throw ValidationError("cannot root an empty tree");
  std::vector<std::vector<int>> adj = tree.adjacency;
  if (n <= 2) {  // no internal node: add a root joined to the leaves
    const int root = int(adj.size());
    adj.emplace_back();
    for (auto& a : adj) a.clear();
    for (size_t i = 0; i < n; ++i) adj[size_t(root)].push_back(int(i)), adj[i].push_back(root);
    CTree out = rooted_at(adj, n, root, std::move(labels));
    out.validate();
    return out;
  }
  // The center is the middle of a longest path u..v; u is the farthest node from leaf 0.
  const auto [d0, p0] = bfs(adj, 0);
  const int u = int(std::max_element(d0.begin(), d0.end()) - d0.begin());
  const auto [du, pu] = bfs(adj, u);
  int v = int(std::max_element(du.begin(), du.end()) - du.begin());
  const int length = du[size_t(v)];
  for (int step = 0; step < length - length / 2; ++step)
    v = pu[size_t(v)];  // lands at distance length/2 from u
  CTree out = rooted_at(adj, n, v, std::move(labels));
  out.validate();
  return out;
}

UnrootedTree to_unrooted(const CTree& tree) {
  UnrootedTree out;
  out.n_leaves = tree.n_leaves;
  out.adjacency.assign(tree.node_count(), {});
  for (size_t v = 0; v < tree.node_count(); ++v)
    for (int c : tree.children[v]) out.adjacency[v].push_back(c), out.adjacency[size_t(c)].push_back(int(v));
  const int root = tree.root;
  if (tree.children[size_t(root)].size() == 2 && tree.n_leaves > 2) {  // suppress the degree-2 root
    const int a = tree.children[size_t(root)][0], b = tree.children[size_t(root)][1];
    auto& la = out.adjacency[size_t(a)];
    auto& lb = out.adjacency[size_t(b)];
    *std::find(la.begin(), la.end(), root) = b;
    *std::find(lb.begin(), lb.end(), root) = a;
    out.adjacency[size_t(root)].clear();
    // Move the last node into the root's slot so ids stay dense.
    const int last = int(out.adjacency.size()) - 1;
    if (root != last) {
      out.adjacency[size_t(root)] = out.adjacency[size_t(last)];
      for (int w : out.adjacency[size_t(root)])
        *std::find(out.adjacency[size_t(w)].begin(), out.adjacency[size_t(w)].end(), last) = root;
    }
    out.adjacency.pop_back();
  }
  return out;
}

std::vector<int> leaf_depths(const CTree& tree) {
  std::vector<int> depth(tree.node_count(), 0);
  std::vector<int> stack{tree.root};
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int c : tree.children[size_t(v)]) depth[size_t(c)] = depth[size_t(v)] + 1, stack.push_back(c);
  }
  depth.resize(tree.n_leaves);
  return depth;
}

std::vector<int> two_ring_counts(const CTree& tree) {
  const auto neighbours = [&](int v) {
    std::vector<int> out = tree.children[size_t(v)];
    if (tree.parent[size_t(v)] >= 0) out.push_back(tree.parent[size_t(v)]);
    return out;
  };
  std::vector<int> count(tree.n_leaves, 0);
  for (size_t i = 0; i < tree.n_leaves; ++i) {
    const int p = tree.parent[i];
    int leaves = 0;
    for (int u : neighbours(p)) {
      leaves += tree.is_leaf(u);
      for (int w : neighbours(u))
        if (w != p) leaves += tree.is_leaf(w);
    }
    count[i] = leaves;
  }
  return count;
}

std::vector<double> selection_probabilities(const CTree& tree) {
  const std::vector<int> d = leaf_depths(tree), s = two_ring_counts(tree);
  std::vector<double> p(tree.n_leaves);
  double total = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    total += p[i] = 1.0 / (double(d[i]) * double(s[i]));  // eq. 1 numerator
  for (double& v : p) v /= total;
  return p;
}

std::vector<size_t> weighted_sample(const std::vector<double>& weights, size_t count, std::mt19937_64& rng) {
  std::vector<std::pair<double, size_t>> keys;
  for (size_t i = 0; i < weights.size(); ++i)
    if (weights[i] > 0.0) {
      const double u = (double(rng() >> 11) + 0.5) * 0x1.0p-53;
      keys.emplace_back(std::log(u) / weights[i], i);  // log of u^(1/w): larger is picked first
    }
  if (count > keys.size())
    throw ValidationError(
        fmt::format("cannot draw {} samples from {} with positive weight", count, keys.size()));
  std::partial_sort(keys.begin(), keys.begin() + std::ptrdiff_t(count), keys.end(),
                    [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<size_t> out;
  for (size_t k = 0; k < count; ++k) out.push_back(keys[k].second);
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// Quoted when parse_newick would not read it back as written: Newick punctuation, or any blank (isspace: also
// \f and \v, which the reader skips before a label; found by tests/fuzz/fuzz_newick).
bool needs_quotes(const std::string& label) {
  return std::any_of(label.begin(), label.end(), [](unsigned char c) {
    return std::string_view("()[]',:;").find(char(c)) != std::string_view::npos || std::isspace(c);
  });
}

std::string quoted(const std::string& label) {
  if (!needs_quotes(label)) return label;
  std::string out = "'";
  for (char c : label) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string to_newick(const CTree& tree) {
  std::string out;
  // Iterative DFS: (node, next child index).
  std::vector<std::pair<int, size_t>> stack{{tree.root, 0}};
  while (!stack.empty()) {
    auto& [v, next] = stack.back();
    if (tree.is_leaf(v)) {
      out += quoted(tree.labels[size_t(v)]);
      stack.pop_back();
      continue;
    }
    const auto& kids = tree.children[size_t(v)];
    if (next == 0) out += '(';
    if (next < kids.size()) {
      if (next > 0) out += ',';
      const int child = kids[next++];
      stack.emplace_back(child, 0);
      continue;
    }
    out += ')';
    stack.pop_back();
  }
  return out + ';';
}

CTree parse_newick(const std::string& text) {
  struct Node {
    int parent = -1;
    std::vector<int> children;
    bool leaf = false;
    std::string label;
  };
  std::vector<Node> nodes;
  std::vector<int> open;  // internal nodes whose ')' is pending
  size_t pos = 0;
  const auto fail = [&](const std::string& why) {
    throw FormatError(fmt::format("Newick: {} at character {}", why, pos + 1));
  };
  const auto skip_blanks = [&] {
    while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
  };
  const auto read_label = [&] {
    std::string label;
    if (pos < text.size() && text[pos] == '\'') {
      for (++pos;; ++pos) {
        if (pos >= text.size()) fail("unterminated quoted label");
        if (text[pos] == '\'') {
          if (pos + 1 < text.size() && text[pos + 1] == '\'')
            label += '\'', ++pos;
          else
            break;
        } else {
          label += text[pos];
        }
      }
      ++pos;
      return label;
    }
    while (pos < text.size() && std::string_view("()[]',:; \t\r\n").find(text[pos]) == std::string_view::npos)
      label += text[pos++];
    return label;
  };
  const auto skip_length = [&] {
    skip_blanks();
    if (pos < text.size() && text[pos] == ':') {
      ++pos;
      skip_blanks();
      const size_t start = pos;
      while (pos < text.size() &&
             std::string_view("0123456789.eE+-").find(text[pos]) != std::string_view::npos)
        ++pos;
      if (pos == start) fail("missing branch length after ':'");
    }
  };
  const auto add_node = [&](bool leaf) {
    nodes.push_back({open.empty() ? -1 : open.back(), {}, leaf, {}});
    const int id = int(nodes.size()) - 1;
    if (!open.empty())
      nodes[size_t(open.back())].children.push_back(id);
    else if (id != 0)
      fail("more than one tree at top level");
    return id;
  };
  bool expect_subtree = true;
  for (;;) {
    skip_blanks();
    if (pos >= text.size()) fail("missing ';'");
    const char c = text[pos];
    if (expect_subtree) {
      if (c == '(') {
        open.push_back(add_node(false));
        ++pos;
        continue;
      }
      const size_t start = pos;
      std::string label = read_label();
      if (label.empty()) {
        pos = start;
        fail(fmt::format("expected a leaf label or '(', found '{}'", c));
      }
      nodes[size_t(add_node(true))].label = std::move(label);
      skip_length();
      expect_subtree = false;
      continue;
    }
    if (c == ',') {
      if (open.empty()) fail("',' outside parentheses");
      ++pos;
      expect_subtree = true;
    } else if (c == ')') {
      if (open.empty()) fail("unbalanced ')'");
      open.pop_back();
      ++pos;
      skip_blanks();
      read_label();  // internal label, ignored
      skip_length();
    } else if (c == ';') {
      if (!open.empty()) fail("missing ')'");
      ++pos;
      skip_blanks();
      if (pos != text.size()) fail("text after ';'");
      break;
    } else {
      fail(fmt::format("unexpected '{}'", c));
    }
  }
  // Renumber: leaves 0..n-1 in order of appearance, then internal nodes.
  std::vector<int> id(nodes.size());
  size_t n_leaves = 0;
  for (size_t v = 0; v < nodes.size(); ++v)
    if (nodes[v].leaf) id[v] = int(n_leaves++);
  int next = int(n_leaves);
  for (size_t v = 0; v < nodes.size(); ++v)
    if (!nodes[v].leaf) id[v] = next++;
  CTree tree;
  tree.n_leaves = n_leaves;
  tree.parent.assign(nodes.size(), -1);
  tree.children.assign(nodes.size(), {});
  tree.labels.resize(n_leaves);
  for (size_t v = 0; v < nodes.size(); ++v) {
    const size_t i = size_t(id[v]);
    tree.parent[i] = nodes[v].parent < 0 ? -1 : id[size_t(nodes[v].parent)];
    for (int c : nodes[v].children) tree.children[i].push_back(id[size_t(c)]);
    if (nodes[v].leaf) tree.labels[i] = nodes[v].label;
    if (nodes[v].parent < 0) tree.root = int(i);
  }
  try {
    tree.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("Newick: {}", e.what()));
  }
  return tree;
}

CTreeBuild build_ctree(const Eigen::MatrixXf& distances, const CTreeOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const std::vector<Quartet> quartets = sample_quartets(distances, options.quartets);
  const auto t1 = Clock::now();
  const UnrootedTree tree = quartets_maxcut(size_t(distances.rows()), quartets, options.qmc);
  const auto t2 = Clock::now();
  CTreeBuild out;
  out.tree = root_at_center(tree);
  out.quartet_count = quartets.size();
  out.quartet_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.qmc_seconds = std::chrono::duration<double>(t2 - t1).count();
  return out;
}

}  // namespace procspace
