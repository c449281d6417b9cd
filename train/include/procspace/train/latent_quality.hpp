// Whether a latent space holds a model's designs (issue 12): per preset the round trip decode(encode(preset))
// and the reach (its nearest shape on a latent grid), in units of the preset's median feature distance to
// uniform random shapes, and the variety of the grid's shapes against that of the model's prior draws.
#pragma once
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "procspace/features/feature_extractor.hpp"
#include "procspace/features/image.hpp"
#include "procspace/train/bundle.hpp"

namespace procspace {
class Renderer;
}

namespace procspace::train {

struct LatentQualityOptions {
  FeatureOptions features;  // the features every distance (feature_distance) is measured on
  int grid = 10;            // grid points per latent axis (grid^code shapes, latent_grid order)
  int yardstick = 200;      // uniform random shapes (seeds seed, seed + 1, ...): the per-preset unit
  // Uniform random shapes (the same seeds, continued) whose nearest to a preset is the reach a latent grid of
  // as many shapes should beat; 0: none.
  int uniform_reach_shapes = 0;
  int prior_draws = 200;  // draws ProceduralModel::random(sample_seed(seed, i)): the variety reference
  uint64_t seed = 1;
  int threads = 1;        // feature workers
  void validate() const;  // throws Error naming the bad field (grid < 2, yardstick or prior_draws < 2)
};

// Called between and within the steps: stage ("presets", "uniform shapes", "prior", "grid", "round trips"),
// shapes done and total in that stage.
using LatentQualityProgress = std::function<void(const std::string& stage, size_t done, size_t total)>;

// The bundle-independent part, computed once per model and shared by every bundle of that model.
struct LatentQualityReference {
  std::string model;
  std::vector<std::string> preset_names;  // ProceduralModel::presets() order
  std::vector<Params> preset_params;      // raw
  std::vector<std::vector<float>> preset_features;
  std::vector<double> unit;           // per preset: median distance to the yardstick shapes
  std::vector<double> uniform_reach;  // per preset: min distance to the uniform reach shapes / unit (or 0)
  double prior_variety = 0.0;         // median pairwise distance of the prior draws
};

struct PresetQuality {
  std::string preset;
  double unit = 0.0;           // median distance from the preset to the yardstick shapes
  double round_trip = 0.0;     // distance(preset, decode(encode(preset))) / unit
  double reach = 0.0;          // min over grid shapes of distance(preset, shape) / unit
  double uniform_reach = 0.0;  // the same over LatentQualityOptions::uniform_reach_shapes uniform shapes
  std::vector<float> code;     // encode(preset), not clamped to the latent box
  Params round_trip_params;    // raw params of decode(encode(preset))
  int nearest = -1;            // latent_grid row of the nearest grid shape
  std::vector<float> nearest_code;
};

struct LatentQuality {
  std::string model;
  int grid = 0;         // points per axis
  int grid_shapes = 0;  // grid^code
  int yardstick = 0;
  int uniform_reach_shapes = 0;
  int prior_draws = 0;
  std::vector<PresetQuality> presets;
  double grid_variety = 0.0;   // median pairwise distance of the decoded grid shapes
  double prior_variety = 0.0;  // median pairwise distance of the prior draws
  double variety_ratio() const { return prior_variety > 0 ? grid_variety / prior_variety : 0.0; }
  double mean_reach() const;
  double max_reach() const;
  double mean_round_trip() const;
  double max_round_trip() const;
  double mean_uniform_reach() const;
  // {"grid_shapes", "presets": [...], "mean_round_trip", ..., "variety_ratio"}: `procspace eval`'s JSON.
  nlohmann::json to_json() const;
};

// Features of the presets, the uniform shapes (yardstick, uniform reach) and the prior draws. Throws
// ParamError for an unknown model, Error for bad options, FeatureBatchError for a shape that cannot be
// described.
LatentQualityReference latent_quality_reference(const std::string& model, const LatentQualityOptions& options,
                                                const LatentQualityProgress& progress = {});
// The bundle's round trips and grid against `reference` (same model and options). Presets are encoded with
// encode_shapes. Throws Error when the reference is for another model.
LatentQuality latent_quality(const Bundle& bundle, const LatentQualityReference& reference,
                             const LatentQualityOptions& options, const LatentQualityProgress& progress = {});

// Latent points (#raw by code) of raw parameter vectors, as `procspace encode` computes them: normalized
// params and, for a params+features bundle, the features its feature source names. Throws Error when the
// bundle's features cannot be computed here (check_feature_layout), ParamError for params outside the spec.
RowMatrixF encode_shapes(const Bundle& bundle, const std::vector<Params>& raw, int threads = 1);
// The designs at latent points (rows), as every tool shows them: decode_params, denormalized, with whole
// parts (ParamSpec::whole_parts, the model's presets as exemplars). Throws Error for points of the wrong
// size.
std::vector<Params> decode_designs(const Bundle& bundle, const RowMatrixF& latent);
Params decode_design(const Bundle& bundle, const Eigen::VectorXf& latent);

// |a - b|, the Euclidean distance of eq. 7 (Yumer et al. 2015) that D_N uses. Throws Error for sizes that
// differ.
double feature_distance(const std::vector<float>& a, const std::vector<float>& b);
// Median of the values (mean of the two middle ones for an even count); 0 for none.
double median(std::vector<double> values);
// Median of distance(rows i, j) over the unordered pairs i < j (0 for fewer than 2 rows).
double median_pairwise_distance(const std::vector<std::vector<float>>& features);

// Per preset a column: the preset, its round trip, its nearest grid shape (shaded, three-quarter view,
// `size` pixels square), labelled with the name and the values. Throws Error when quality is not the
// bundle's.
Image render_reach_sheet(const Bundle& bundle, const LatentQuality& quality, int size, Renderer& renderer);

}  // namespace procspace::train
