// Quartets of shapes from pairwise distances (four-point condition), sampled so that n in the thousands never
// enumerates all C(n,4); and the plain-text quartet file read by `procspace qmc`.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace procspace {

// Largest quartet weight accepted: the four-point weights lie in [0, 1], and sums of millions of weights
// near DBL_MAX (1e308) overflow the Quartets MaxCut arithmetic to inf / NaN.
inline constexpr double kMaxQuartetWeight = 1e9;

// The unrooted quartet topology ab|cd (a, b on one side of the inner edge, c, d on the other), weight in
// [0, kMaxQuartetWeight].
struct Quartet {
  int a = 0, b = 0, c = 0, d = 0;
  double weight = 1.0;
  void validate(
      size_t n_taxa) const;  // throws ValidationError: index out of range, repeated taxon, bad weight
};

// Distance between items i and j (symmetric, >= 0).
using DistanceFn = std::function<double(size_t i, size_t j)>;
// n by n symmetric matrix of distance(i, j), zero diagonal. Throws ValidationError on NaN or negative values.
Eigen::MatrixXf distance_matrix(size_t n, const DistanceFn& distance);

// Four-point condition: of S1 = d_ab + d_cd, S2 = d_ac + d_bd, S3 = d_ad + d_bc the smallest gives the
// topology. Weight = (S_mid - S_min) / S_mid in [0, 1]: the relative margin of the winner over the runner-up
// (for a tree metric S_mid - S_min is twice the inner edge length); 0 when the two smallest tie.
Quartet four_point_quartet(int a, int b, int c, int d, const Eigen::MatrixXf& distances);

// All C(n,4) quartets (ties of weight 0 are dropped). Only for small n.
std::vector<Quartet> all_quartets(const Eigen::MatrixXf& distances);

// Sampling strategy ("multi-scale partners"): every taxon i anchors `per_taxon` quartets {i, j, k, l}; each
// partner is drawn at a log-uniform rank r in [1, n-1] of i's neighbours sorted by distance (rank 1 is the
// nearest), so a taxon is compared with near and far shapes at every scale: small clades deep in the tree get
// quartets with three or four of their members, which uniform random quartets almost never give. Total count
// m = n * per_taxon with per_taxon = ceil(per_taxon_log2 * log2 n) unless set; weight-0 quartets are dropped.
// When C(n,4) <= m, all quartets are used instead.
struct QuartetSampling {
  double per_taxon_log2 = 12.0;  // per_taxon = ceil(per_taxon_log2 * log2(n)) when per_taxon == 0
  size_t per_taxon = 0;
  int near_partners = 2;  // partners drawn at log-uniform rank; the other 3 - near_partners uniformly
  uint64_t seed = 1;
};
size_t quartet_quota(size_t n, const QuartetSampling& options);  // per_taxon actually used for n taxa
std::vector<Quartet> sample_quartets(const Eigen::MatrixXf& distances, const QuartetSampling& options = {});

// A quartet file: one quartet per line "a b c d [weight]" meaning ab|cd; labels are any whitespace-free
// tokens;
// '#' starts a comment; blank lines are skipped. Quartet taxa index into `labels` (first-appearance order).
struct LabeledQuartets {
  std::vector<std::string> labels;
  std::vector<Quartet> quartets;
};
// Throws FormatError "<source>:<line>: ..." for a malformed line (token count, weight not a number in
// [0, kMaxQuartetWeight], a label repeated within the quartet) or a file without quartets.
LabeledQuartets parse_quartets(const std::string& text, const std::string& source = "quartets");

}  // namespace procspace
