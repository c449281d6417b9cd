// Shape context (Belongie, Malik & Puzicha 2002) of a silhouette mask, pooled into one fixed-length
// histogram. Used per light-field view (Chen et al. 2003) and on the Trees front render (Yumer et al. 2015,
// "Shape features").
#pragma once
#include <Eigen/Core>
#include <vector>

#include "procspace/features/image.hpp"

namespace procspace {

struct ShapeContextOptions {
  int points = 100;  // K points sampled on the contours
  int radial_bins = 5;
  int angular_bins = 12;
  double inner_radius = 0.125;  // radial bin edges log-spaced in [inner, outer] x mean pairwise distance
  double outer_radius = 2.0;
  int threshold = 128;  // mask pixels >= threshold are inside the shape

  int bins() const { return radial_bins * angular_bins; }
  void validate() const;  // throws Error naming the bad field
};

// K points spaced uniformly by arc length along all contours (outer and holes) of the mask's pixels >=
// threshold, in pixel coordinates (x right, y down). Deterministic. Empty when the mask holds no shape.
std::vector<Eigen::Vector2f> sample_contour_points(const Image& mask, int count, int threshold = 128);

// One normalized log-polar histogram per point (#points by bins(), row-major): bin = r * angular_bins + a,
// r the log-distance bin (distances below inner x mean go to r = 0, beyond outer x mean are dropped),
// a the angle of q - p counter-clockwise from +x (y up), uniform over 2 pi. Rows with no neighbour are zero.
std::vector<float> point_histograms(const std::vector<Eigen::Vector2f>& points,
                                    const ShapeContextOptions& options);

// The pooled descriptor of a mask (bins() values): the mean of the K point histograms, so it sums to 1, or
// all zeros when the mask has fewer than 2 contour points or no extent. Scale and translation invariant;
// rotation sensitive (silhouettes of procedural shapes are consistently oriented). Throws Error for a mask
// that is not 1-channel or options that fail validate().
std::vector<float> shape_context(const Image& mask, const ShapeContextOptions& options = {});

// Chi-square distance 1/2 sum (a - b)^2 / (a + b), terms with a + b = 0 skipped (Belongie eq. 2).
// Throws Error when the sizes differ.
float chi_square_distance(const std::vector<float>& a, const std::vector<float>& b);

}  // namespace procspace
