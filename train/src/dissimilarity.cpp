#include "procspace/train/dissimilarity.hpp"

#include <fmt/format.h>

#include <cmath>

#include "procspace/models/error.hpp"
#include "procspace/train/latent_quality.hpp"

namespace procspace::train {

RowMatrixF latent_grid(const Bundle& bundle, int density) {
  if (density < 2) throw Error(fmt::format("latent grid density {} must be >= 2", density));
  const int code = bundle.architecture.code;
  const auto count = static_cast<Eigen::Index>(std::pow(density, code));
  RowMatrixF grid(count, code);
  for (Eigen::Index i = 0; i < count; ++i) {
    Eigen::Index rest = i;
    for (int k = 0; k < code; ++k) {
      const double t = static_cast<double>(rest % density) / (density - 1);
      rest /= density;
      grid(i, k) =
          static_cast<float>(bundle.latent_min(k) + t * (bundle.latent_max(k) - bundle.latent_min(k)));
    }
  }
  return grid;
}

double cumulative_dissimilarity(const RowMatrixF& grid_features, int density, int code) {
  const auto count = static_cast<Eigen::Index>(std::pow(density, code));
  if (grid_features.rows() != count)
    throw Error(
        fmt::format("dissimilarity: {} feature rows for a {}^{} grid", grid_features.rows(), density, code));
  double d = 0.0;
  for (Eigen::Index i = 0; i < count; ++i) {
    Eigen::Index stride = 1;
    for (int k = 0; k < code; ++k, stride *= density) {
      const Eigen::Index coord = (i / stride) % density;
      // eq. 7: neighbours along axis k on both sides (boundary points have fewer).
      if (coord > 0) d += (grid_features.row(i) - grid_features.row(i - stride)).norm();
      if (coord + 1 < density) d += (grid_features.row(i) - grid_features.row(i + stride)).norm();
    }
  }
  return d;
}

double mean_pairwise_distance(const RowMatrixF& features) {
  const Eigen::Index n = features.rows();
  if (n < 2) return 0.0;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = i + 1; j < n; ++j) sum += (features.row(i) - features.row(j)).norm();
  return sum / (static_cast<double>(n) * static_cast<double>(n - 1) / 2);
}

DissimilarityResult dissimilarity_of_grid(const RowMatrixF& grid_features, int density, int code) {
  DissimilarityResult r;
  r.density = density;
  r.samples = static_cast<int>(grid_features.rows());
  r.d = cumulative_dissimilarity(grid_features, density, code);
  // Each axis has density - 1 neighbour pairs per line and density^(code-1) lines; eq. 7 counts each twice.
  r.neighbour_terms = 2 * code * (density - 1) * static_cast<int>(std::pow(density, code - 1));
  r.spread = mean_pairwise_distance(grid_features);
  return r;
}

DissimilarityResult cumulative_dissimilarity(const Bundle& bundle, const FeatureOptions& features,
                                             int density, int threads) {
  const ProceduralModel& m = model(bundle.model);
  const std::vector<Params> raw = decode_designs(bundle, latent_grid(bundle, density));
  const std::vector<std::vector<float>> f = extract_features(m, raw, features, threads);
  RowMatrixF fm(static_cast<Eigen::Index>(f.size()), f.empty() ? 0 : static_cast<Eigen::Index>(f[0].size()));
  for (size_t i = 0; i < f.size(); ++i)
    fm.row(static_cast<Eigen::Index>(i)) = Eigen::Map<const Eigen::RowVectorXf>(f[i].data(), fm.cols());
  return dissimilarity_of_grid(fm, density, bundle.architecture.code);
}

nlohmann::json DissimilarityComparison::to_json() const {
  return {{"density", density},
          {"samples", ours.samples},
          {"D", ours.d},
          {"D_baseline", baseline.d},
          {"D_N", d_n()},
          {"spread", ours.spread},
          {"spread_baseline", baseline.spread},
          {"relative", ours.relative()},
          {"relative_baseline", baseline.relative()},
          {"D_N_relative", d_n_relative()}};
}

DissimilarityComparison compare_dissimilarity(const Bundle& ours, const Bundle& baseline,
                                              const FeatureOptions& features, int density, int threads) {
  if (ours.model != baseline.model)
    throw Error(fmt::format("bundles are for '{}' and '{}'", ours.model, baseline.model));
  return {density, cumulative_dissimilarity(ours, features, density, threads),
          cumulative_dissimilarity(baseline, features, density, threads)};
}

}  // namespace procspace::train
