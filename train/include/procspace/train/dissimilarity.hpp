// Cumulative shape dissimilarity of a latent space (Yumer et al. 2015, eq. 7, Figure 6): shapes decoded on a
// uniform grid over the latent box, features recomputed from the generated meshes, summed over axis
// neighbours.
#pragma once
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace::train {

struct DissimilarityResult {
  int density = 0;  // grid points per latent axis
  int samples = 0;  // density^code
  double d = 0.0;   // eq. 7: sum_i sum_{j in N_i} |f_i - f_j| (Euclidean norm, each neighbour pair twice)
};

// Latent points of the uniform grid: `density` per axis from latent_min to latent_max, axis 0 fastest.
RowMatrixF latent_grid(const Bundle& bundle, int density);
// eq. 7 for one density; N_i are the up to 2*code grid neighbours along the latent axes. `threads` feature
// workers. Throws Error for density < 2, ParamError for a bundle whose model is not registered.
DissimilarityResult cumulative_dissimilarity(const Bundle& bundle, const FeatureOptions& features,
                                             int density, int threads = 1);
// eq. 7 from precomputed per-grid-point features (rows in latent_grid order), for tests.
double cumulative_dissimilarity(const RowMatrixF& grid_features, int density, int code);

}  // namespace procspace::train
