#include "procspace/sampling/dataset.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <type_traits>

#include "procspace/models/atomic_file.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/procedural_model.hpp"
#include "procspace/sampling/ctree.hpp"

namespace procspace {
namespace {
constexpr const char* kDatasetFormat = "procspace-dataset";
}  // namespace

void Dataset::validate() const {
  const auto fail = [](const std::string& why) { throw ValidationError(fmt::format("dataset: {}", why)); };
  if (model.empty()) fail("field 'model' is empty");
  if (spec_hash.empty()) fail("field 'spec_hash' is empty");
  if (prior != "design" && prior != "uniform")
    fail(fmt::format("pool prior '{}' is not design or uniform", prior));
  if (!(kde_fraction >= 0.0 && kde_fraction <= 1.0))
    fail(fmt::format("pool kde_fraction = {} is not in [0, 1]", kde_fraction));
  params.validate();
  features.validate();
  if (params.rows == 0 || params.cols == 0) fail("params is empty");
  if (features.rows != params.rows)
    fail(fmt::format("features has {} rows, params {}", features.rows, params.rows));
  if (sample_seeds.size() != rows())
    fail(fmt::format("'sample_seeds' has {} entries for {} rows", sample_seeds.size(), rows()));
  if (selected_leaves.size() != rows())
    fail(fmt::format("'selected_leaves' has {} entries for {} rows", selected_leaves.size(), rows()));
  for (size_t i = 0; i < params.data.size(); ++i) {
    const float v = params.data[i];
    if (!(v >= 0.0f && v <= 1.0f))
      fail(fmt::format("params[{}][{}] = {} is not in [0, 1]", i / params.cols, i % params.cols, v));
  }
  for (size_t i = 0; i < features.data.size(); ++i)
    if (!std::isfinite(features.data[i]))
      fail(fmt::format("features[{}][{}] is not finite", i / features.cols, i % features.cols));
  try {
    feature_source.validate(model, features.cols);
  } catch (const ValidationError& e) {
    fail(e.what());
  }
  for (double e : energies)
    if (!std::isfinite(e) || e < 0.0) fail(fmt::format("'energies' holds {}", e));
  if (!(w > 0.0 && w < 1.0)) fail(fmt::format("'w' = {} is not in (0, 1)", w));
  for (size_t leaf : selected_leaves)
    if (leaf >= pool_size) fail(fmt::format("selected leaf {} is outside the pool of {}", leaf, pool_size));
  if (!ctree_newick.empty()) {
    CTree tree;
    try {
      tree = parse_newick(ctree_newick);
    } catch (const FormatError& e) {
      fail(fmt::format("'ctree': {}", e.what()));
    }
    if (tree.n_leaves > pool_size)
      fail(fmt::format("'ctree' has {} leaves, pool_size is {}", tree.n_leaves, pool_size));
    std::set<size_t> leaves;
    for (const std::string& label : tree.labels) {
      size_t used = 0, index = 0;
      try {
        index = std::stoul(label, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != label.size() || index >= pool_size)
        fail(fmt::format("'ctree' leaf '{}' is not a pool index below {}", label, pool_size));
      leaves.insert(index);
    }
    for (size_t leaf : selected_leaves)
      if (!leaves.count(leaf)) fail(fmt::format("selected leaf {} is not a leaf of 'ctree'", leaf));
  }
}

Dataset make_dataset(const SamplerResult& result, const SamplerOptions& options, const std::string& model,
                     const std::string& spec_hash, const FeatureSource& features) {
  Dataset d;
  d.model = model;
  d.spec_hash = spec_hash;
  d.seed = options.seed;
  d.energies = result.energies;
  d.w = options.w;
  d.converged = result.converged;
  d.pool_size = result.pool_seeds.size();
  d.feature_source = features;
  d.ctree_newick = to_newick(result.ctree);
  d.selected_leaves = result.selected;
  const size_t rows = result.selected.size();
  d.params = {rows, options.dimension, {}};
  d.features = {rows, result.features.empty() ? 0 : result.features[0].size(), {}};
  for (size_t r = 0; r < rows; ++r) {
    d.sample_seeds.push_back(result.pool_seeds[result.selected[r]]);
    for (double v : result.params[r]) d.params.data.push_back(static_cast<float>(v));
    d.features.data.insert(d.features.data.end(), result.features[r].begin(), result.features[r].end());
  }
  return d;
}

void save_dataset(const Dataset& dataset, const std::string& dir) {
  dataset.validate();
  const nlohmann::json manifest = {
      {"format", kDatasetFormat},
      {"version", Dataset::kVersion},
      {"model", dataset.model},
      {"spec_hash", dataset.spec_hash},
      {"seed", dataset.seed},
      {"rows", dataset.rows()},
      {"param_count", dataset.params.cols},
      {"feature_count", dataset.features.cols},
      {"iterations", dataset.iterations()},
      {"energies", dataset.energies},
      {"w", dataset.w},
      {"converged", dataset.converged},
      {"pool_size", dataset.pool_size},
      {"feature_layout", to_json(dataset.feature_source.layout)},
      {"feature_options",
       dataset.feature_source.options ? to_json(*dataset.feature_source.options) : nlohmann::json(nullptr)},
      {"sample_seeds", dataset.sample_seeds},
      {"pool",
       {{"prior", dataset.prior},
        {"kde_fraction", dataset.kde_fraction},
        {"kde_landmarks", dataset.kde_landmarks}}},
      {"selected_leaves", dataset.selected_leaves},
      {"ctree", dataset.ctree_newick},
  };
  write_directory_atomically(dir, [&](const std::string& tmp) {
    write_file_atomically((std::filesystem::path(tmp) / "manifest.json").string(), manifest.dump(2) + "\n");
    write_npy(dataset.params, (std::filesystem::path(tmp) / "params.npy").string());
    write_npy(dataset.features, (std::filesystem::path(tmp) / "features.npy").string());
  });
}

Dataset load_dataset(const std::string& dir, const std::string& expected_spec_hash) {
  const std::string manifest_path = (std::filesystem::path(dir) / "manifest.json").string();
  const nlohmann::json m = parse_json(read_file(manifest_path), manifest_path);
  const auto field = [&](const char* name) -> const nlohmann::json& {
    if (!m.is_object() || !m.contains(name))
      throw FormatError(fmt::format("{}: missing field '{}'", manifest_path, name));
    return m.at(name);
  };
  const auto get = [&]<typename T>(const char* name, T& out) {
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      out = json_integer<T>(field(name), name, manifest_path);
    } else if constexpr (std::is_same_v<T, std::vector<uint64_t>> || std::is_same_v<T, std::vector<size_t>>) {
      if (!field(name).is_array())
        throw FormatError(fmt::format("{}: field '{}' is not an array", manifest_path, name));
      out.clear();
      for (const nlohmann::json& v : field(name))
        out.push_back(json_integer<typename T::value_type>(v, name, manifest_path));
    } else {
      try {
        out = field(name).get<T>();
      } catch (const nlohmann::json::exception&) {
        throw FormatError(
            fmt::format("{}: field '{}' has the wrong type ({})", manifest_path, name, field(name).dump()));
      }
    }
  };
  std::string format;
  get("format", format);
  if (format != kDatasetFormat)
    throw FormatError(
        fmt::format("{}: field 'format' is '{}', not '{}'{}", manifest_path, format, kDatasetFormat,
                    format == "procspace-bundle" ? " (this is a trained bundle, not a dataset)" : ""));
  int version = 0;
  get("version", version);
  if (version != 1 && version != Dataset::kVersion)
    throw FormatError(fmt::format("{}: field 'version' is {}, this build reads 1 and {}", manifest_path,
                                  version, Dataset::kVersion));
  Dataset d;
  size_t rows = 0, param_count = 0, feature_count = 0, iterations = 0;
  get("model", d.model);
  get("spec_hash", d.spec_hash);
  get("seed", d.seed);
  get("rows", rows);
  get("param_count", param_count);
  get("feature_count", feature_count);
  get("iterations", iterations);
  get("energies", d.energies);
  get("w", d.w);
  get("converged", d.converged);
  get("pool_size", d.pool_size);
  get("sample_seeds", d.sample_seeds);
  get("selected_leaves", d.selected_leaves);
  get("ctree", d.ctree_newick);
  if (m.contains("pool")) {  // absent before the design prior: uniform draws
    nlohmann::json pool;
    get("pool", pool);
    try {
      d.prior = pool.at("prior").get<std::string>();
      d.kde_fraction = pool.at("kde_fraction").get<double>();
      d.kde_landmarks = pool.at("kde_landmarks").get<std::string>();
    } catch (const nlohmann::json::exception&) {
      throw FormatError(fmt::format("{}: field 'pool' is malformed ({})", manifest_path, pool.dump()));
    }
  }
  nlohmann::json layout;
  get("feature_layout", layout);
  if (!layout.is_array() || layout.empty())
    throw FormatError(fmt::format("{}: field 'feature_layout' is not a non-empty array", manifest_path));
  d.feature_source.layout = feature_layout_from_json(layout, manifest_path + " feature_layout");
  if (version >= 2) {
    nlohmann::json options;
    get("feature_options", options);
    if (!options.is_null())
      d.feature_source.options = feature_options_from_json(options, manifest_path + " feature_options");
  } else if (same_layout(feature_layout(d.model, FeatureOptions{}), d.feature_source.layout)) {
    d.feature_source.options = FeatureOptions{};  // what every version 1 writer used
  }
  const std::vector<std::string> known = model_names();
  if (std::find(known.begin(), known.end(), d.model) == known.end())
    throw FormatError(fmt::format("{}: field 'model' is '{}', not a known model ({})", manifest_path, d.model,
                                  fmt::join(known, ", ")));
  const ParamSpec& spec = model(d.model).spec();
  if (!expected_spec_hash.empty() && d.spec_hash != expected_spec_hash)
    throw ParamError(
        fmt::format("{}: field 'spec_hash' is {}, the model's spec is {} (the model changed since sampling)",
                    manifest_path, d.spec_hash, expected_spec_hash));
  if (d.spec_hash != spec.hash())
    throw FormatError(
        fmt::format("{}: field 'spec_hash' is {}, the '{}' model's spec is {} (another model, or it changed "
                    "since sampling)",
                    manifest_path, d.spec_hash, d.model, spec.hash()));
  if (param_count != spec.size())
    throw FormatError(fmt::format("{}: field 'param_count' is {}, the '{}' model has {} parameters",
                                  manifest_path, param_count, d.model, spec.size()));
  if (iterations != d.energies.size())
    throw FormatError(fmt::format("{}: field 'iterations' is {} but 'energies' has {}", manifest_path,
                                  iterations, d.energies.size()));
  d.params = read_npy((std::filesystem::path(dir) / "params.npy").string(), NpyValues::kFinite);
  d.features = read_npy((std::filesystem::path(dir) / "features.npy").string(), NpyValues::kFinite);
  const auto shape = [&](const char* file, const NpyArray& a, size_t cols, const char* cols_field) {
    if (a.rows != rows)
      throw FormatError(
          fmt::format("{}: {} has {} rows, field 'rows' says {}", manifest_path, file, a.rows, rows));
    if (a.cols != cols)
      throw FormatError(fmt::format("{}: {} has {} columns, field '{}' says {}", manifest_path, file, a.cols,
                                    cols_field, cols));
  };
  shape("params.npy", d.params, param_count, "param_count");
  shape("features.npy", d.features, feature_count, "feature_count");
  try {
    d.validate();
  } catch (const ValidationError& e) {
    throw FormatError(fmt::format("{}: {}", manifest_path, e.what()));
  }
  return d;
}

}  // namespace procspace
