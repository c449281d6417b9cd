#include "procspace/sampling/qmc.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <random>

#include "procspace/models/error.hpp"
#include "procspace/models/parallel_for.hpp"

namespace procspace {

void UnrootedTree::validate(bool binary) const {
  const size_t nodes = adjacency.size();
  if (nodes < n_leaves)
    throw ValidationError(fmt::format("tree has {} nodes for {} leaves", nodes, n_leaves));
  if (nodes == 0) return;
  size_t edges = 0;
  for (size_t v = 0; v < nodes; ++v) {
    const size_t degree = adjacency[v].size();
    edges += degree;
    for (int u : adjacency[v]) {
      if (u < 0 || static_cast<size_t>(u) >= nodes || u == int(v))
        throw ValidationError(fmt::format("node {} has a bad neighbour {}", v, u));
      const auto& back = adjacency[size_t(u)];
      if (std::find(back.begin(), back.end(), int(v)) == back.end())
        throw ValidationError(fmt::format("edge {}-{} is not symmetric", v, u));
    }
    if (v < n_leaves && n_leaves >= 2 && degree != 1)
      throw ValidationError(fmt::format("leaf {} has degree {}", v, degree));
    if (v >= n_leaves && binary && degree != 3)
      throw ValidationError(fmt::format("internal node {} has degree {}, not 3", v, degree));
  }
  if (edges / 2 != nodes - 1) throw ValidationError(fmt::format("{} nodes but {} edges", nodes, edges / 2));
  std::vector<char> seen(nodes, 0);
  std::vector<int> stack{0};
  seen[0] = 1;
  size_t reached = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int u : adjacency[size_t(v)])
      if (!seen[size_t(u)]) seen[size_t(u)] = 1, ++reached, stack.push_back(u);
  }
  if (reached != nodes)
    throw ValidationError(fmt::format("tree is not connected ({} of {} nodes)", reached, nodes));
}

namespace {

constexpr int kMaxExhaustive = 24;  // 2^23 cuts: the most exhaustive_cut is allowed to walk

// good1/bad1 > good2/bad2 without dividing (bad may be 0); ties go to more good for no more bad.
bool ratio_better(double g1, double b1, double g2, double b2) {
  const double lhs = g1 * b2, rhs = g2 * b1;
  return lhs > rhs + 1e-12 * (std::abs(lhs) + std::abs(rhs)) || (lhs >= rhs && g1 > g2 && b1 <= b2);
}

// Recursive QMC over a growing pool of node ids: taxa (real and artificial) and internal nodes share ids.
class MaxCutSolver {
 public:
  MaxCutSolver(size_t n, const QmcOptions& options) : n_(n), options_(options), rng_(options.seed), adj_(n) {}

  void solve(std::vector<int> taxa, std::vector<Quartet> quartets);
  UnrootedTree result() const;

 private:
  int new_node() {
    adj_.emplace_back();
    return static_cast<int>(adj_.size()) - 1;
  }
  void connect(int u, int v) {
    adj_[size_t(u)].push_back(v);
    adj_[size_t(v)].push_back(u);
  }
  // Removes artificial leaves xa, xb and joins their neighbours (Snir & Rao 2010: the merge of two subtrees).
  void join(int xa, int xb);
  // +1 / -1 side per local taxon.
  Eigen::VectorXd best_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad);
  // Weight of the local quartets whose two bad edges are both cut (ab|cd split as ac|bd or ad|bc).
  double violated_weight(const Eigen::VectorXd& x) const;
  // Single flips that raise good / (bad + penalty * violated) while the cut has violated quartets.
  void violation_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, Eigen::VectorXd& x);
  Eigen::VectorXd exhaustive_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad);
  // Eigenvector of the smallest eigenvalue of Good - alpha*Bad (the spectral relaxation of its max cut).
  Eigen::VectorXd spectral_start(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, double alpha);
  Eigen::VectorXd sweep_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad,
                            const std::vector<Eigen::Index>& order) const;
  // A rank-2 start's random angles (drawn apart from the cut, so that the starts of one step can run on
  // several threads with the draws in the one-thread order), and its cut.
  Eigen::VectorXd rank2_angles(Eigen::Index s);
  Eigen::VectorXd rank2_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, double alpha,
                            Eigen::VectorXd theta) const;
  // These and the cuts above read the solver's options and cut_quartets_ only: safe on several threads.
  void local_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, double alpha,
                    Eigen::VectorXd& x) const;
  void ratio_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, Eigen::VectorXd& x) const;

  size_t n_;
  QmcOptions options_;
  std::mt19937_64 rng_;
  std::vector<std::vector<int>> adj_;
  std::vector<int> local_;             // id -> local index while a node is being cut
  std::vector<Quartet> cut_quartets_;  // the quartets of the node being cut, in local indices
};

void MaxCutSolver::join(int xa, int xb) {
  const int na = adj_[size_t(xa)].at(0), nb = adj_[size_t(xb)].at(0);
  auto unlink = [&](int v, int leaf) {
    auto& list = adj_[size_t(v)];
    list.erase(std::find(list.begin(), list.end(), leaf));
  };
  unlink(na, xa);
  unlink(nb, xb);
  adj_[size_t(xa)].clear();
  adj_[size_t(xb)].clear();
  connect(na, nb);
}

Eigen::VectorXd MaxCutSolver::spectral_start(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad,
                                             double alpha) {
  const Eigen::Index s = good.rows();
  Eigen::VectorXd v(s);
  if (s < options_.exact_eigen_below) {
    // Max cut of W maximizes sum W_ij (1 - x_i x_j): relax to the eigenvector of W's smallest eigenvalue.
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(good - alpha * bad);
    v = eig.eigenvectors().col(0);
  } else {
    // Power iteration on c I - W, c a Gershgorin bound, gives the same eigenvector.
    const double c = (good.cwiseAbs() + alpha * bad.cwiseAbs()).rowwise().sum().maxCoeff() + 1e-12;
    std::normal_distribution<double> normal;
    for (Eigen::Index i = 0; i < s; ++i) v(i) = normal(rng_);
    for (int it = 0; it < options_.power_iterations; ++it) {
      Eigen::VectorXd next = c * v - good * v + alpha * (bad * v);
      const double norm = next.norm();
      if (norm == 0.0) break;
      v = next / norm;
    }
  }
  return v;
}

Eigen::VectorXd MaxCutSolver::sweep_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad,
                                        const std::vector<Eigen::Index>& order) const {
  // Moves taxa to the +1 side one at a time in `order`; keeps the best-ratio cut with >= 2 taxa a side.
  const Eigen::Index s = good.rows();
  Eigen::VectorXd x = -Eigen::VectorXd::Ones(s), best;
  Eigen::VectorXd hg = good * x, hb = bad * x;
  double g = 0.0, b = 0.0, best_g = -1.0, best_b = 1.0;
  for (Eigen::Index k = 0; k + 2 < s; ++k) {
    const Eigen::Index i = order[size_t(k)];
    g += x(i) * hg(i), b += x(i) * hb(i);
    x(i) = 1.0;
    hg += 2.0 * good.col(i);
    hb += 2.0 * bad.col(i);
    if (k >= 1 && ratio_better(g, std::max(0.0, b), best_g, best_b))
      best = x, best_g = g, best_b = std::max(0.0, b);
  }
  return best;
}

Eigen::VectorXd MaxCutSolver::rank2_angles(Eigen::Index s) {
  std::uniform_real_distribution<double> angle(0.0, 2.0 * std::numbers::pi);
  Eigen::VectorXd theta(s);
  for (Eigen::Index i = 0; i < s; ++i) theta(i) = angle(rng_);
  return theta;
}

Eigen::VectorXd MaxCutSolver::rank2_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, double alpha,
                                        Eigen::VectorXd theta) const {
  // Burer-Monteiro-Zhang (2002) rank-2 relaxation of max cut of W = Good - alpha*Bad: unit vectors at angles
  // theta minimizing sum W_ij cos(theta_i - theta_j), by exact coordinate steps; then every half-plane cut.
  const Eigen::Index s = good.rows();
  const Eigen::MatrixXd w = good - alpha * bad;
  Eigen::VectorXd c(s), sn(s);
  for (Eigen::Index i = 0; i < s; ++i) c(i) = std::cos(theta(i)), sn(i) = std::sin(theta(i));
  Eigen::VectorXd wc = w * c, ws = w * sn;
  for (int sweep = 0; sweep < options_.rank2_sweeps; ++sweep)
    for (Eigen::Index i = 0; i < s; ++i) {
      const double t = std::atan2(-ws(i), -wc(i));  // points away from the weighted neighbours
      const double dc = std::cos(t) - c(i), ds = std::sin(t) - sn(i);
      theta(i) = t, c(i) += dc, sn(i) += ds;
      wc += dc * w.col(i);
      ws += ds * w.col(i);
    }
  // Half-plane cuts {theta in [phi, phi + pi)}: sorted by angle, a window of the doubled circle.
  std::vector<Eigen::Index> order(static_cast<size_t>(s));
  std::iota(order.begin(), order.end(), Eigen::Index(0));
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return theta(a) < theta(b); });
  Eigen::VectorXd x = -Eigen::VectorXd::Ones(s), best;
  Eigen::VectorXd hg = good * x, hb = bad * x;
  double g = 0.0, b = 0.0, best_g = -1.0, best_b = 1.0;
  Eigen::Index plus = 0;
  const auto flip = [&](Eigen::Index i) {
    g += x(i) * hg(i), b += x(i) * hb(i);
    x(i) = -x(i);
    plus += x(i) > 0 ? 1 : -1;
    hg += (2.0 * x(i)) * good.col(i);
    hb += (2.0 * x(i)) * bad.col(i);
  };
  size_t tail = 0;  // window [head, tail) of order, wrapping, holds the angles within pi of order[head]
  for (size_t head = 0; head < size_t(s); ++head) {
    if (head > 0 && x(order[head - 1]) > 0) flip(order[head - 1]);
    if (tail < head) tail = head;
    while (tail < head + size_t(s)) {
      const Eigen::Index j = order[tail % size_t(s)];
      const double gap = theta(j) - theta(order[head]) + (tail >= size_t(s) ? 2.0 * std::numbers::pi : 0.0);
      if (gap >= std::numbers::pi) break;
      if (x(j) < 0) flip(j);
      ++tail;
    }
    if (plus >= 2 && s - plus >= 2 && ratio_better(g, std::max(0.0, b), best_g, best_b))
      best = x, best_g = g, best_b = std::max(0.0, b);
  }
  return best;
}

void MaxCutSolver::local_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad, double alpha,
                                Eigen::VectorXd& x) const {
  const Eigen::Index s = x.size();
  Eigen::Index plus = (x.array() > 0).count();
  // Both sides must keep at least 2 taxa: first repair a start that violates it.
  Eigen::VectorXd h = good * x - alpha * (bad * x);  // flipping i changes the cut of W by x_i h_i
  const auto flip = [&](Eigen::Index i) {
    x(i) = -x(i);
    plus += x(i) > 0 ? 1 : -1;
    h += (2.0 * x(i)) * (good.col(i) - alpha * bad.col(i));
  };
  while (plus < 2 || s - plus < 2) {
    const double from = plus < 2 ? -1.0 : 1.0;
    Eigen::Index best = -1;
    for (Eigen::Index i = 0; i < s; ++i)
      if (x(i) == from && (best < 0 || x(i) * h(i) > x(best) * h(best))) best = i;
    flip(best);
  }
  const double scale = 1e-12 * (good.cwiseAbs().sum() + alpha * bad.cwiseAbs().sum() + 1.0);
  for (Eigen::Index moves = 0; moves < 20 * s; ++moves) {
    Eigen::Index best = -1;
    double best_gain = scale;
    for (Eigen::Index i = 0; i < s; ++i) {
      const double gain = x(i) * h(i);
      if (gain <= best_gain) continue;
      if ((x(i) > 0 ? plus : s - plus) <= 2) continue;
      best = i, best_gain = gain;
    }
    if (best < 0) break;
    flip(best);
  }
}

void MaxCutSolver::ratio_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad,
                                Eigen::VectorXd& x) const {
  // Single flips that raise good(cut)/bad(cut) itself; flipping i adds x_i (G x)_i to the good cut, same for
  // bad.
  const Eigen::Index s = x.size();
  Eigen::Index plus = (x.array() > 0).count();
  Eigen::VectorXd hg = good * x, hb = bad * x;
  double g = (good.sum() - x.dot(hg)) / 4.0, b = (bad.sum() - x.dot(hb)) / 4.0;
  const double eps = 1e-12 * (good.sum() + bad.sum() + 1.0);
  for (Eigen::Index moves = 0; moves < 20 * s; ++moves) {
    Eigen::Index best = -1;
    double best_g = g, best_b = b;
    for (Eigen::Index i = 0; i < s; ++i) {
      if ((x(i) > 0 ? plus : s - plus) <= 2) continue;
      const double gi = g + x(i) * hg(i), bi = std::max(0.0, b + x(i) * hb(i));
      if (gi > eps && ratio_better(gi, bi, best_g, best_b)) best = i, best_g = gi, best_b = bi;
    }
    if (best < 0) break;
    x(best) = -x(best);
    plus += x(best) > 0 ? 1 : -1;
    hg += (2.0 * x(best)) * good.col(best);
    hb += (2.0 * x(best)) * bad.col(best);
    g = best_g, b = best_b;
  }
}

double MaxCutSolver::violated_weight(const Eigen::VectorXd& x) const {
  double total = 0.0;
  for (const Quartet& q : cut_quartets_)
    if (x(q.a) != x(q.b) && x(q.c) != x(q.d)) total += q.weight;
  return total;
}

void MaxCutSolver::violation_search(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad,
                                    Eigen::VectorXd& x) {
  const Eigen::Index s = x.size();
  const double penalty = options_.violation_penalty;
  std::vector<std::vector<int>> incident(static_cast<size_t>(s));
  for (size_t k = 0; k < cut_quartets_.size(); ++k)
    for (int t : {cut_quartets_[k].a, cut_quartets_[k].b, cut_quartets_[k].c, cut_quartets_[k].d})
      incident[size_t(t)].push_back(int(k));
  const auto violated = [&](const Quartet& q) { return x(q.a) != x(q.b) && x(q.c) != x(q.d); };
  Eigen::Index plus = (x.array() > 0).count();
  Eigen::VectorXd hg = good * x, hb = bad * x;
  double g = (good.sum() - x.dot(hg)) / 4.0, b = (bad.sum() - x.dot(hb)) / 4.0, v = violated_weight(x);
  for (Eigen::Index moves = 0; moves < 2 * s && v > 0.0; ++moves) {
    Eigen::Index best = -1;
    double best_g = g, best_b = b + penalty * v, best_v = v;
    for (Eigen::Index i = 0; i < s; ++i) {
      if ((x(i) > 0 ? plus : s - plus) <= 2) continue;
      double dv = 0.0;
      for (int k : incident[size_t(i)])
        dv -= violated(cut_quartets_[size_t(k)]) ? cut_quartets_[size_t(k)].weight : 0.0;
      x(i) = -x(i);
      for (int k : incident[size_t(i)])
        dv += violated(cut_quartets_[size_t(k)]) ? cut_quartets_[size_t(k)].weight : 0.0;
      x(i) = -x(i);
      const double gi = g + x(i) * hg(i),
                   bi = std::max(0.0, b + x(i) * hb(i)) + penalty * std::max(0.0, v + dv);
      if (ratio_better(gi, bi, best_g, best_b))
        best = i, best_g = gi, best_b = bi, best_v = std::max(0.0, v + dv);
    }
    if (best < 0) break;
    g += x(best) * hg(best), b = std::max(0.0, b + x(best) * hb(best)), v = best_v;
    x(best) = -x(best);
    plus += x(best) > 0 ? 1 : -1;
    hg += (2.0 * x(best)) * good.col(best);
    hb += (2.0 * x(best)) * bad.col(best);
  }
}

Eigen::VectorXd MaxCutSolver::exhaustive_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad) {
  // Gray-code walk over every cut with taxon 0 on the +1 side; flipping i moves x_i (M x)_i into the cut.
  const Eigen::Index s = good.rows();
  Eigen::VectorXd x = Eigen::VectorXd::Ones(s), best = x;
  Eigen::VectorXd hg = good * x, hb = bad * x;
  double g = 0.0, b = 0.0, best_g = -1.0, best_b = 1.0;
  Eigen::Index plus = s;
  for (uint64_t step = 1; step < (uint64_t(1) << (s - 1)); ++step) {
    const Eigen::Index i = Eigen::Index(std::countr_zero(step)) + 1;
    g += x(i) * hg(i), b += x(i) * hb(i);
    x(i) = -x(i);
    plus += x(i) > 0 ? 1 : -1;
    hg += (2.0 * x(i)) * good.col(i);
    hb += (2.0 * x(i)) * bad.col(i);
    if (plus < 2 || s - plus < 2) continue;
    // The penalized ratio is at most the plain one: count violations only for cuts that could win.
    if (!ratio_better(g, std::max(0.0, b), best_g, best_b)) continue;
    const double penalized = std::max(0.0, b) + options_.violation_penalty * violated_weight(x);
    if (ratio_better(g, penalized, best_g, best_b)) best = x, best_g = g, best_b = penalized;
  }
  return best;
}

Eigen::VectorXd MaxCutSolver::best_cut(const Eigen::MatrixXd& good, const Eigen::MatrixXd& bad) {
  if (good.rows() <= std::min(options_.exhaustive_below, kMaxExhaustive)) return exhaustive_cut(good, bad);
  // Cut weight of a +-1 vector: (sum(M) - x^T M x) / 4.
  const double good_total = good.sum(), bad_total = bad.sum();
  const auto score = [&](const Eigen::VectorXd& x) {
    return std::pair{(good_total - x.dot(good * x)) / 4.0,
                     (bad_total - x.dot(bad * x)) / 4.0 + options_.violation_penalty * violated_weight(x)};
  };
  // Dinkelbach search on alpha: a cut of Good - alpha*Bad with positive value has ratio above alpha. Every
  // start (spectral, the best so far, random) is a local max cut of Good - alpha*Bad polished by single
  // flips on the ratio itself; the best ratio wins.
  double alpha = 1.0;
  Eigen::VectorXd best;
  std::pair<double, double> best_gb{-1.0, 1.0};
  // Each start is made (its random draws taken beforehand, in the order of a one-thread search) and polished
  // on its own, on up to options_.threads threads from kParallelFrom taxa; then the starts are compared in
  // their order: the same cuts as one start after the other.
  constexpr Eigen::Index kParallelFrom = 64;
  const int threads = good.rows() >= kParallelFrom ? std::max(1, options_.threads) : 1;
  const auto consider_all = [&](const std::vector<std::function<Eigen::VectorXd()>>& starts) {
    std::vector<Eigen::VectorXd> xs(starts.size());
    std::vector<std::pair<double, double>> gbs(starts.size());
    parallel_for(static_cast<Eigen::Index>(starts.size()), threads, [&](Eigen::Index k) {
      Eigen::VectorXd x = starts[size_t(k)]();
      if (x.size() == 0) return;  // a rank-2 start whose every half-plane left a side below 2 taxa
      local_search(good, bad, alpha, x);
      ratio_search(good, bad, x);
      gbs[size_t(k)] = score(x);
      xs[size_t(k)] = std::move(x);
    });
    for (size_t k = 0; k < xs.size(); ++k)
      if (xs[k].size() > 0 &&
          (best.size() == 0 || ratio_better(gbs[k].first, gbs[k].second, best_gb.first, best_gb.second)))
        best = std::move(xs[k]), best_gb = gbs[k];
  };
  for (int step = 0; step < options_.alpha_steps; ++step) {
    const std::pair<double, double> before = best_gb;
    const Eigen::VectorXd v = spectral_start(good, bad, alpha);
    std::vector<Eigen::Index> order(size_t(v.size()));
    std::iota(order.begin(), order.end(), Eigen::Index(0));
    std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) { return v(a) < v(b); });
    std::vector<std::function<Eigen::VectorXd()>> starts{
        [&] { return Eigen::VectorXd(v.unaryExpr([](double e) { return e >= 0.0 ? 1.0 : -1.0; })); },
        [&] { return sweep_cut(good, bad, order); }};
    std::vector<Eigen::VectorXd> angles;
    for (int r = 0; r < options_.rank2_starts; ++r) angles.push_back(rank2_angles(good.rows()));
    for (const Eigen::VectorXd& theta : angles)
      starts.push_back([&] { return rank2_cut(good, bad, alpha, theta); });
    consider_all(starts);
    // The best so far polished at this alpha (after this step's starts above), then the random starts.
    starts.clear();
    const Eigen::VectorXd so_far = best;
    if (step > 0) starts.push_back([&] { return so_far; });
    std::vector<Eigen::VectorXd> ys;
    for (int r = 0; r < options_.random_starts; ++r) {
      Eigen::VectorXd y(good.rows());
      for (Eigen::Index i = 0; i < y.size(); ++i) y(i) = (rng_() & 1) ? 1.0 : -1.0;
      ys.push_back(std::move(y));
    }
    for (const Eigen::VectorXd& y : ys) starts.push_back([&] { return y; });
    consider_all(starts);
    if (step > 0 && !ratio_better(best_gb.first, best_gb.second, before.first, before.second)) break;
    if (best_gb.second <= 1e-12 * (best_gb.first + 1.0)) break;  // no bad edge cut: nothing beats it
    alpha = best_gb.first / best_gb.second;
  }
  if (options_.violation_penalty > 0.0) violation_search(good, bad, best);
  return best;
}

void MaxCutSolver::solve(std::vector<int> taxa, std::vector<Quartet> quartets) {
  const size_t s = taxa.size();
  if (s <= 3) {
    if (s == 2) connect(taxa[0], taxa[1]);
    if (s == 3) {
      const int center = new_node();
      for (int t : taxa) connect(center, t);
    }
    return;
  }
  if (local_.size() < adj_.size()) local_.resize(adj_.size() + 2 * n_, -1);
  for (size_t i = 0; i < s; ++i) local_[size_t(taxa[i])] = int(i);
  std::vector<char> in_first(s, 0);  // side of each local taxon
  if (quartets.empty()) {
    for (size_t i = 0; i < s / 2; ++i) in_first[i] = 1;
  } else {
    const auto size = static_cast<Eigen::Index>(s);
    Eigen::MatrixXd good = Eigen::MatrixXd::Zero(size, size), bad = Eigen::MatrixXd::Zero(size, size);
    // Snir & Rao 2010: ab|cd adds w to the bad edges a-b, c-d (keep together) and to the good a-c, a-d, b-c,
    // b-d (cut them).
    for (const Quartet& q : quartets) {
      const int a = local_[size_t(q.a)], b = local_[size_t(q.b)], c = local_[size_t(q.c)],
                d = local_[size_t(q.d)];
      const double w = q.weight;
      bad(a, b) += w, bad(b, a) += w, bad(c, d) += w, bad(d, c) += w;
      for (int u : {a, b})
        for (int v : {c, d}) good(u, v) += w, good(v, u) += w;
    }
    cut_quartets_.clear();
    for (const Quartet& q : quartets)
      cut_quartets_.push_back(
          {local_[size_t(q.a)], local_[size_t(q.b)], local_[size_t(q.c)], local_[size_t(q.d)], q.weight});
    const Eigen::VectorXd x = best_cut(good, bad);
    for (size_t i = 0; i < s; ++i) in_first[i] = x(Eigen::Index(i)) > 0 ? 1 : 0;
  }
  // Snir & Rao 2010's artificial taxa: x_first stands for the second side inside the first subproblem, and
  // vice versa; a 3-1 quartet keeps its three with the lone taxon replaced, a 4-0 one goes down unchanged.
  const int x_first = new_node(), x_second = new_node();
  std::vector<int> first, second;
  for (size_t i = 0; i < s; ++i) (in_first[i] ? first : second).push_back(taxa[i]);
  first.push_back(x_first);
  second.push_back(x_second);
  std::vector<Quartet> q_first, q_second;
  for (const Quartet& q : quartets) {
    const int t[4] = {q.a, q.b, q.c, q.d};
    int count = 0, lone = -1;
    for (int k = 0; k < 4; ++k) count += in_first[size_t(local_[size_t(t[k])])];
    if (count == 4) {
      q_first.push_back(q);
    } else if (count == 0) {
      q_second.push_back(q);
    } else if (count == 3 || count == 1) {
      const char lone_side = count == 3 ? 0 : 1;
      for (int k = 0; k < 4; ++k)
        if (in_first[size_t(local_[size_t(t[k])])] == lone_side) lone = k;
      Quartet r = q;
      int* slots[4] = {&r.a, &r.b, &r.c, &r.d};
      *slots[lone] = count == 3 ? x_first : x_second;
      (count == 3 ? q_first : q_second).push_back(r);
    }  // 2-2: satisfied or violated, resolved by this cut either way
  }
  for (int t : taxa) local_[size_t(t)] = -1;
  std::vector<Quartet>().swap(quartets);
  std::vector<int>().swap(taxa);
  solve(std::move(first), std::move(q_first));
  solve(std::move(second), std::move(q_second));
  join(x_first, x_second);
}

UnrootedTree MaxCutSolver::result() const {
  std::vector<int> id(adj_.size(), -1);
  int next = static_cast<int>(n_);
  for (size_t v = 0; v < adj_.size(); ++v) {
    if (v < n_)
      id[v] = int(v);
    else if (!adj_[v].empty())
      id[v] = next++;
  }
  UnrootedTree tree;
  tree.n_leaves = n_;
  tree.adjacency.resize(size_t(next));
  for (size_t v = 0; v < adj_.size(); ++v)
    for (int u : adj_[v]) tree.adjacency[size_t(id[v])].push_back(id[size_t(u)]);
  return tree;
}

}  // namespace

UnrootedTree quartets_maxcut(size_t n_taxa, const std::vector<Quartet>& quartets, const QmcOptions& options) {
  for (const Quartet& q : quartets) q.validate(n_taxa);
  MaxCutSolver solver(n_taxa, options);
  std::vector<int> taxa(n_taxa);
  for (size_t i = 0; i < n_taxa; ++i) taxa[i] = int(i);
  std::vector<Quartet> used;
  used.reserve(quartets.size());
  for (const Quartet& q : quartets)
    if (q.weight > 0.0) used.push_back(q);
  solver.solve(std::move(taxa), std::move(used));
  return solver.result();
}

}  // namespace procspace
