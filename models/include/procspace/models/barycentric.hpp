// Generalized barycentric coordinates on a regular polygon (Meyer, Barr, Lee, Desbrun 2002; Floater 2003):
// the explorer's interpolation weights over N saved models (Yumer et al. 2015, "Shape interpolation").
#pragma once
#include <Eigen/Core>
#include <vector>

namespace procspace {

using Polygon = std::vector<Eigen::Vector2d>;  // vertices in counter-clockwise order

enum class BarycentricKind { kWachspress, kMeanValue };

// The N vertices of a regular polygon of circumradius 1 centred at the origin, counter-clockwise, the first
// at the top (0, 1). N = 1 gives the centre, N = 2 a horizontal segment from (-1, 0) to (1, 0).
Polygon regular_polygon(int n);

// Whether x lies inside or on the boundary of the convex polygon (within tolerance).
bool contains(const Polygon& polygon, const Eigen::Vector2d& x, double tolerance = 1e-12);
// The point of the convex polygon nearest to x (x itself when inside): how handles dragged outside behave.
Eigen::Vector2d clamp_to_polygon(const Polygon& polygon, const Eigen::Vector2d& x);

// Weights w_i >= 0 (inside), sum 1, w_i(v_j) = delta_ij, linear along edges, smooth inside.
// A point outside is first clamped to the polygon. N = 1 gives {1}; N = 2 the linear weights along the
// segment. Throws Error for an empty polygon.
// Wachspress: w_i = A(v_{i-1}, v_i, v_{i+1}) / (A(x, v_{i-1}, v_i) A(x, v_i, v_{i+1})), normalized.
std::vector<double> wachspress_coordinates(const Polygon& polygon, const Eigen::Vector2d& x);
// Mean value: w_i = (tan(a_{i-1} / 2) + tan(a_i / 2)) / |v_i - x|, a_i the angle at x in (x, v_i, v_{i+1}).
std::vector<double> mean_value_coordinates(const Polygon& polygon, const Eigen::Vector2d& x);
std::vector<double> barycentric_coordinates(BarycentricKind kind, const Polygon& polygon,
                                            const Eigen::Vector2d& x);

// sum_i w_i z_i: the blended latent point (the interpolation is linear in the latent space).
Eigen::VectorXf blend(const std::vector<double>& weights, const std::vector<Eigen::VectorXf>& points);

}  // namespace procspace
