#include "procspace/train/latent_quality.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "procspace/features/renderer.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/sampler.hpp"
#include "procspace/train/dissimilarity.hpp"

namespace procspace::train {

double feature_distance(const std::vector<float>& a, const std::vector<float>& b) {
  if (a.size() != b.size())
    throw Error(fmt::format("feature distance of vectors of sizes {} and {}", a.size(), b.size()));
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (double(a[i]) - double(b[i])) * (double(a[i]) - double(b[i]));
  return std::sqrt(sum);
}

namespace {

std::vector<std::vector<float>> features_of(const ProceduralModel& m, const std::vector<Params>& raw,
                                            const LatentQualityOptions& o, const std::string& stage,
                                            const LatentQualityProgress& progress) {
  if (progress) progress(stage, 0, raw.size());
  return extract_features(m, raw, o.features, o.threads, [&](size_t done, size_t total) {
    if (progress) progress(stage, done, total);
  });
}

std::vector<float> row_of(const RowMatrixF& m, Eigen::Index i) {
  return {m.row(i).data(), m.row(i).data() + m.cols()};
}

template <typename Get>
double mean_of(const std::vector<PresetQuality>& presets, Get get) {
  if (presets.empty()) return 0.0;
  double sum = 0.0;
  for (const PresetQuality& p : presets) sum += get(p);
  return sum / static_cast<double>(presets.size());
}

template <typename Get>
double max_of(const std::vector<PresetQuality>& presets, Get get) {
  double m = 0.0;
  for (const PresetQuality& p : presets) m = std::max(m, get(p));
  return m;
}

}  // namespace

void LatentQualityOptions::validate() const {
  features.validate();
  if (grid < 2) throw Error(fmt::format("latent quality: --grid {} is below 2 points per axis", grid));
  if (yardstick < 2) throw Error(fmt::format("latent quality: --yardstick {} is below 2 shapes", yardstick));
  if (prior_draws < 2)
    throw Error(fmt::format("latent quality: {} prior draws (need at least 2)", prior_draws));
  if (uniform_reach_shapes < 0)
    throw Error(fmt::format("latent quality: {} uniform reach shapes", uniform_reach_shapes));
  if (threads < 1) throw Error(fmt::format("latent quality: {} threads (need at least 1)", threads));
}

double LatentQuality::mean_uniform_reach() const {
  return mean_of(presets, [](const PresetQuality& p) { return p.uniform_reach; });
}
double LatentQuality::mean_reach() const {
  return mean_of(presets, [](const PresetQuality& p) { return p.reach; });
}
double LatentQuality::max_reach() const {
  return max_of(presets, [](const PresetQuality& p) { return p.reach; });
}
double LatentQuality::mean_round_trip() const {
  return mean_of(presets, [](const PresetQuality& p) { return p.round_trip; });
}
double LatentQuality::max_round_trip() const {
  return max_of(presets, [](const PresetQuality& p) { return p.round_trip; });
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
  return (lower + upper) / 2;
}

double median_pairwise_distance(const std::vector<std::vector<float>>& features) {
  std::vector<double> d;
  if (features.size() < 2) return 0.0;
  d.reserve(features.size() * (features.size() - 1) / 2);
  for (size_t i = 0; i < features.size(); ++i)
    for (size_t j = i + 1; j < features.size(); ++j) d.push_back(feature_distance(features[i], features[j]));
  return median(std::move(d));
}

std::vector<Params> decode_designs(const Bundle& bundle, const RowMatrixF& latent) {
  const ProceduralModel& m = model(bundle.model);
  std::vector<Params> presets;
  for (const Preset& p : m.presets()) presets.push_back(m.preset(p.name));
  const RowMatrixF unit = decode_params(bundle, latent);
  std::vector<Params> raw;
  raw.reserve(static_cast<size_t>(unit.rows()));
  for (Eigen::Index i = 0; i < unit.rows(); ++i)
    raw.push_back(m.spec().whole_parts(
        m.spec().denormalize(std::vector<double>(unit.row(i).data(), unit.row(i).data() + unit.cols())),
        presets));
  return raw;
}

Params decode_design(const Bundle& bundle, const Eigen::VectorXf& latent) {
  return decode_designs(bundle, latent.transpose()).front();
}

RowMatrixF encode_shapes(const Bundle& bundle, const std::vector<Params>& raw, int threads) {
  const ProceduralModel& m = model(bundle.model);
  RowMatrixF p(static_cast<Eigen::Index>(raw.size()), bundle.architecture.param_dim);
  for (size_t i = 0; i < raw.size(); ++i) {
    const std::vector<double> unit = m.spec().normalize(raw[i]);
    if (static_cast<int>(unit.size()) != bundle.architecture.param_dim)
      throw Error(fmt::format("{} params for a bundle of {}", unit.size(), bundle.architecture.param_dim));
    for (size_t j = 0; j < unit.size(); ++j)
      p(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = static_cast<float>(unit[j]);
  }
  RowMatrixF f;
  if (bundle.architecture.feature_dim > 0) {
    // The features are computed as the training dataset's were (the bundle's feature source).
    const FeatureOptions options = feature_options_for_encode(bundle);
    check_feature_layout(bundle, feature_layout(bundle.model, options));
    const std::vector<std::vector<float>> features = extract_features(m, raw, options, threads);
    f.resize(p.rows(), bundle.architecture.feature_dim);
    for (size_t i = 0; i < features.size(); ++i)
      f.row(static_cast<Eigen::Index>(i)) =
          Eigen::Map<const Eigen::RowVectorXf>(features[i].data(), f.cols());
  }
  return encode(bundle, p, f);
}

LatentQualityReference latent_quality_reference(const std::string& model_name,
                                                const LatentQualityOptions& options,
                                                const LatentQualityProgress& progress) {
  options.validate();
  const ProceduralModel& m = model(model_name);
  LatentQualityReference r;
  r.model = model_name;
  for (const Preset& p : m.presets()) {
    r.preset_names.push_back(p.name);
    r.preset_params.push_back(m.preset(p.name));
  }
  r.preset_features = features_of(m, r.preset_params, options, "presets", progress);

  // The yardstick is uniform whatever the model's prior: exactly the uniform draw of sample seed s. The
  // uniform reach shapes continue the same seeds (the yardstick shapes are their first ones).
  std::vector<Params> uniform;
  for (int i = 0; i < std::max(options.yardstick, options.uniform_reach_shapes); ++i)
    uniform.push_back(
        m.spec().denormalize(unit_params_from_seed(options.seed + uint64_t(i), m.spec().size())));
  const std::vector<std::vector<float>> uniform_features =
      features_of(m, uniform, options, "uniform shapes", progress);
  for (const std::vector<float>& preset : r.preset_features) {
    std::vector<double> d;
    for (const std::vector<float>& u : uniform_features) d.push_back(feature_distance(preset, u));
    r.unit.push_back(median({d.begin(), d.begin() + options.yardstick}));
    const auto reach_end = d.begin() + options.uniform_reach_shapes;
    r.uniform_reach.push_back(options.uniform_reach_shapes > 0 && r.unit.back() > 0
                                  ? *std::min_element(d.begin(), reach_end) / r.unit.back()
                                  : 0.0);
  }

  std::vector<Params> prior;
  for (int i = 0; i < options.prior_draws; ++i)
    prior.push_back(m.random(sample_seed(options.seed, uint64_t(i))));
  r.prior_variety = median_pairwise_distance(features_of(m, prior, options, "prior", progress));
  return r;
}

LatentQuality latent_quality(const Bundle& bundle, const LatentQualityReference& reference,
                             const LatentQualityOptions& options, const LatentQualityProgress& progress) {
  options.validate();
  if (bundle.model != reference.model)
    throw Error(fmt::format("latent quality: the bundle is for '{}', the reference for '{}'", bundle.model,
                            reference.model));
  const ProceduralModel& m = model(bundle.model);
  LatentQuality q;
  q.model = bundle.model;
  q.grid = options.grid;
  q.yardstick = options.yardstick;
  q.uniform_reach_shapes = options.uniform_reach_shapes;
  q.prior_draws = options.prior_draws;
  q.prior_variety = reference.prior_variety;

  // The grid's features once, shared by every preset's reach.
  const RowMatrixF grid = latent_grid(bundle, options.grid);
  q.grid_shapes = static_cast<int>(grid.rows());
  const std::vector<std::vector<float>> grid_features =
      features_of(m, decode_designs(bundle, grid), options, "grid", progress);
  q.grid_variety = median_pairwise_distance(grid_features);

  const RowMatrixF codes = encode_shapes(bundle, reference.preset_params, options.threads);
  const std::vector<Params> trips = decode_designs(bundle, codes);
  const std::vector<std::vector<float>> trip_features =
      features_of(m, trips, options, "round trips", progress);

  for (size_t i = 0; i < reference.preset_names.size(); ++i) {
    PresetQuality p;
    p.preset = reference.preset_names[i];
    p.unit = reference.unit[i];
    p.uniform_reach = reference.uniform_reach[i];
    const std::vector<float>& f = reference.preset_features[i];
    const double unit = p.unit > 0 ? p.unit : 1.0;
    p.code = row_of(codes, static_cast<Eigen::Index>(i));
    p.round_trip_params = trips[i];
    p.round_trip = feature_distance(f, trip_features[i]) / unit;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < grid_features.size(); ++g) {
      const double d = feature_distance(f, grid_features[g]);
      if (d < nearest) nearest = d, p.nearest = static_cast<int>(g);
    }
    p.reach = nearest / unit;
    p.nearest_code = row_of(grid, p.nearest);
    q.presets.push_back(std::move(p));
  }
  return q;
}

Image render_reach_sheet(const Bundle& bundle, const LatentQuality& quality, int size, Renderer& renderer) {
  if (bundle.model != quality.model)
    throw Error(fmt::format("reach sheet: the bundle is for '{}', the measurement for '{}'", bundle.model,
                            quality.model));
  const ProceduralModel& m = model(bundle.model);
  std::vector<Image> tiles[3];
  std::vector<std::string> labels[3];
  for (const PresetQuality& p : quality.presets) {
    const Params nearest =
        decode_design(bundle, Eigen::Map<const Eigen::VectorXf>(
                                  p.nearest_code.data(), static_cast<Eigen::Index>(p.nearest_code.size())));
    const Params shapes[3] = {m.preset(p.preset), p.round_trip_params, nearest};
    for (int row = 0; row < 3; ++row)
      tiles[row].push_back(renderer.shaded(m.generate(shapes[row]), three_quarter_view(), size, size));
    // compose_sheet's labels take ~7 px a character: long names are cut to the tile.
    const size_t fit = static_cast<size_t>(std::max(4, size / 7));
    labels[0].push_back(p.preset.size() <= fit ? p.preset : p.preset.substr(0, fit - 2) + "..");
    labels[1].push_back(fmt::format("round trip {:.2f}", p.round_trip));
    labels[2].push_back(fmt::format("reach {:.2f}", p.reach));
  }
  std::vector<Image> all;
  std::vector<std::string> all_labels;
  for (int row = 0; row < 3; ++row) {
    all.insert(all.end(), tiles[row].begin(), tiles[row].end());
    all_labels.insert(all_labels.end(), labels[row].begin(), labels[row].end());
  }
  if (all.empty()) throw Error(fmt::format("reach sheet: '{}' has no presets", quality.model));
  return compose_sheet(all, all_labels, static_cast<int>(quality.presets.size()));
}

nlohmann::json LatentQuality::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const PresetQuality& p : presets)
    rows.push_back({{"preset", p.preset},
                    {"unit", p.unit},
                    {"round_trip", p.round_trip},
                    {"reach", p.reach},
                    {"uniform_reach", p.uniform_reach},
                    {"code", p.code},
                    {"nearest", p.nearest},
                    {"nearest_code", p.nearest_code}});
  return {{"grid_shapes", grid_shapes},
          {"presets", rows},
          {"mean_round_trip", mean_round_trip()},
          {"max_round_trip", max_round_trip()},
          {"mean_reach", mean_reach()},
          {"max_reach", max_reach()},
          {"mean_uniform_reach", mean_uniform_reach()},
          {"grid_variety", grid_variety},
          {"prior_variety", prior_variety},
          {"variety_ratio", variety_ratio()}};
}

}  // namespace procspace::train
