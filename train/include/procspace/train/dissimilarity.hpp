// Cumulative shape dissimilarity of a latent space (Yumer et al. 2015, eq. 7, Figure 6): shapes decoded on a
// uniform grid over the latent box, features recomputed from the generated meshes, summed over axis
// neighbours.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::train {

struct DissimilarityResult {
  int density = 0;  // grid points per latent axis
  int samples = 0;  // density^code
  double d = 0.0;   // eq. 7: sum_i sum_{j in N_i} |f_i - f_j| (Euclidean norm, each neighbour pair twice)
  int neighbour_terms = 0;  // terms of the eq. 7 sum (2 x axis-neighbour pairs)
  // Mean |f_i - f_j| over all pairs of grid shapes: the shape variety the grid covers. Eq. 7 is not
  // normalized by it, so a space that decodes everything to one shape has D = 0; d / neighbour_terms / spread
  // (relative()) compares smoothness at equal variety.
  double spread = 0.0;
  double relative() const { return neighbour_terms > 0 && spread > 0 ? d / neighbour_terms / spread : 0.0; }
};

// eq. 7 of a space and of the params-only baseline at one density (Figure 6): D_N = D / D_baseline, and
// the same at equal variety.
struct DissimilarityComparison {
  int density = 0;
  DissimilarityResult ours, baseline;
  double d_n() const { return baseline.d > 0 ? ours.d / baseline.d : 0.0; }
  double d_n_relative() const {
    return baseline.relative() > 0 ? ours.relative() / baseline.relative() : 0.0;
  }
  // {"density", "samples", "D", "D_baseline", "D_N", "spread", "spread_baseline", "relative",
  // "relative_baseline", "D_N_relative"}: a row of `procspace eval`'s JSON.
  nlohmann::json to_json() const;
};
// Both spaces measured with the same `features` (those `ours` was trained on). Throws Error for bundles of
// different models, and what cumulative_dissimilarity throws.
DissimilarityComparison compare_dissimilarity(const Bundle& ours, const Bundle& baseline,
                                              const FeatureOptions& features, int density, int threads = 1);

// Latent points of the uniform grid: `density` per axis from latent_min to latent_max, axis 0 fastest.
RowMatrixF latent_grid(const Bundle& bundle, int density);
// eq. 7 for one density; N_i are the up to 2*code grid neighbours along the latent axes. `threads` feature
// workers. Throws Error for density < 2, ParamError for a bundle whose model is not registered.
DissimilarityResult cumulative_dissimilarity(const Bundle& bundle, const FeatureOptions& features,
                                             int density, int threads = 1);
// eq. 7 from precomputed per-grid-point features (rows in latent_grid order), for tests.
double cumulative_dissimilarity(const RowMatrixF& grid_features, int density, int code);
// DissimilarityResult (d, neighbour_terms, spread) from precomputed per-grid-point features.
DissimilarityResult dissimilarity_of_grid(const RowMatrixF& grid_features, int density, int code);
// Mean Euclidean distance over all unordered pairs of rows (0 for fewer than 2 rows).
double mean_pairwise_distance(const RowMatrixF& features);

}  // namespace procspace::train
