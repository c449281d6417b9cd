#include "procspace/models/barycentric.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "procspace/models/error.hpp"

namespace procspace {
namespace {

// Signed area of triangle (a, b, c), positive when counter-clockwise.
double area(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
}

Eigen::Vector2d nearest_on_segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                   const Eigen::Vector2d& x) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  if (len2 == 0.0) return a;
  const double t = std::clamp((x - a).dot(d) / len2, 0.0, 1.0);
  return a + t * d;
}

// Weights for x on (or within kOnBoundary of) a vertex or an edge: the linear weights of that edge.
constexpr double kOnBoundary = 1e-12;
bool boundary_weights(const Polygon& p, const Eigen::Vector2d& x, std::vector<double>& w) {
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = p[i];
    const Eigen::Vector2d& b = p[(i + 1) % n];
    const Eigen::Vector2d q = nearest_on_segment(a, b, x);
    if ((q - x).norm() > kOnBoundary) continue;
    const double len = (b - a).norm();
    const double t = len == 0.0 ? 0.0 : (q - a).norm() / len;
    w.assign(n, 0.0);
    w[i] += 1.0 - t;
    w[(i + 1) % n] += t;
    return true;
  }
  return false;
}

void normalize(std::vector<double>& w) {
  double sum = 0.0;
  for (double v : w) sum += v;
  for (double& v : w) v /= sum;
}

// Handles N < 3 and boundary points; returns false when the general formula must be used.
bool special_cases(const Polygon& p, const Eigen::Vector2d& x, std::vector<double>& w) {
  if (p.empty()) throw Error("barycentric coordinates: the polygon has no vertices");
  if (p.size() == 1) {
    w = {1.0};
    return true;
  }
  if (p.size() == 2) {
    const Eigen::Vector2d q = nearest_on_segment(p[0], p[1], x);
    const double len = (p[1] - p[0]).norm();
    const double t = len == 0.0 ? 0.0 : (q - p[0]).norm() / len;
    w = {1.0 - t, t};
    return true;
  }
  return boundary_weights(p, x, w);
}

}  // namespace

Polygon regular_polygon(int n) {
  if (n < 1) throw Error(fmt::format("regular_polygon: needs at least 1 vertex, got {}", n));
  if (n == 1) return {Eigen::Vector2d::Zero()};
  if (n == 2) return {Eigen::Vector2d(-1, 0), Eigen::Vector2d(1, 0)};
  Polygon p;
  for (int i = 0; i < n; ++i) {
    const double a = std::numbers::pi / 2 + 2 * std::numbers::pi * i / n;
    p.emplace_back(std::cos(a), std::sin(a));
  }
  return p;
}

bool contains(const Polygon& p, const Eigen::Vector2d& x, double tolerance) {
  if (p.size() < 3) return !p.empty() && (clamp_to_polygon(p, x) - x).norm() <= tolerance;
  for (size_t i = 0; i < p.size(); ++i)
    if (area(p[i], p[(i + 1) % p.size()], x) < -tolerance) return false;
  return true;
}

Eigen::Vector2d clamp_to_polygon(const Polygon& p, const Eigen::Vector2d& x) {
  if (p.empty()) throw Error("clamp_to_polygon: the polygon has no vertices");
  if (p.size() == 1) return p[0];
  if (p.size() == 2) return nearest_on_segment(p[0], p[1], x);
  if (contains(p, x, 0.0)) return x;
  Eigen::Vector2d best = p[0];
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d q = nearest_on_segment(p[i], p[(i + 1) % p.size()], x);
    if ((q - x).norm() < best_d) {
      best_d = (q - x).norm();
      best = q;
    }
  }
  return best;
}

std::vector<double> wachspress_coordinates(const Polygon& p, const Eigen::Vector2d& x_in) {
  std::vector<double> w;
  const Eigen::Vector2d x = p.empty() ? x_in : clamp_to_polygon(p, x_in);
  if (special_cases(p, x, w)) return w;
  const size_t n = p.size();
  w.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& prev = p[(i + n - 1) % n];
    const Eigen::Vector2d& next = p[(i + 1) % n];
    // Meyer et al. 2002: w_i = A(v_{i-1}, v_i, v_{i+1}) / (A(x, v_{i-1}, v_i) A(x, v_i, v_{i+1})).
    w[i] = area(prev, p[i], next) / (area(x, prev, p[i]) * area(x, p[i], next));
  }
  normalize(w);
  return w;
}

std::vector<double> mean_value_coordinates(const Polygon& p, const Eigen::Vector2d& x_in) {
  std::vector<double> w;
  const Eigen::Vector2d x = p.empty() ? x_in : clamp_to_polygon(p, x_in);
  if (special_cases(p, x, w)) return w;
  const size_t n = p.size();
  std::vector<double> tan_half(n);  // tan(a_i / 2), a_i the angle at x between v_i and v_{i+1}
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = p[i] - x;
    const Eigen::Vector2d b = p[(i + 1) % n] - x;
    const double cross = a.x() * b.y() - a.y() * b.x();
    const double angle = std::atan2(cross, a.dot(b));
    tan_half[i] = std::tan(angle / 2);
  }
  w.resize(n);
  // Floater 2003: w_i = (tan(a_{i-1}/2) + tan(a_i/2)) / |v_i - x|.
  for (size_t i = 0; i < n; ++i) w[i] = (tan_half[(i + n - 1) % n] + tan_half[i]) / (p[i] - x).norm();
  normalize(w);
  return w;
}

std::vector<double> barycentric_coordinates(BarycentricKind kind, const Polygon& polygon,
                                            const Eigen::Vector2d& x) {
  return kind == BarycentricKind::kWachspress ? wachspress_coordinates(polygon, x)
                                              : mean_value_coordinates(polygon, x);
}

Eigen::VectorXf blend(const std::vector<double>& weights, const std::vector<Eigen::VectorXf>& points) {
  if (weights.size() != points.size() || points.empty())
    throw Error(fmt::format("blend: {} weights for {} points", weights.size(), points.size()));
  Eigen::VectorXf z = Eigen::VectorXf::Zero(points[0].size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (points[i].size() != z.size())
      throw Error(
          fmt::format("blend: point {} has {} coordinates, expected {}", i, points[i].size(), z.size()));
    z += static_cast<float>(weights[i]) * points[i];
  }
  return z;
}

}  // namespace procspace
