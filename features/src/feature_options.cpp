#include "procspace/features/feature_options.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "procspace/features/light_field.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "procspace/models/procedural_model.hpp"

namespace procspace {
namespace {

using nlohmann::json;

const char* tree_features_name(TreeFeatures t) {
  return t == TreeFeatures::kLightField ? "light-field" : "front";
}

}  // namespace

void FeatureOptions::validate() const {
  if (views < 1 || views > kLightFieldViews)
    throw Error(fmt::format("feature views {} is outside 1..{}", views, kLightFieldViews));
  if (size < 16 || size > kMaxLightFieldSize)
    throw Error(fmt::format("feature render size {} is outside 16..{}", size, kMaxLightFieldSize));
  if (front_supersample < 1 || front_supersample > 4)
    throw Error(fmt::format("front render supersampling {} is outside 1..4", front_supersample));
  if (front_points < 2) throw Error(fmt::format("front shape-context points {} must be >= 2", front_points));
  if (texton_training_shapes < 1)
    throw Error(fmt::format("texton training shapes must be positive, got {}", texton_training_shapes));
  shape_context.validate();
  textons.validate();
}

std::string default_texton_dictionary_path(const FeatureOptions& o) {
  namespace fs = std::filesystem;
  fs::path dir;
  if (const char* d = std::getenv("PROCSPACE_CACHE_DIR"); d && *d) {
    dir = d;
  } else if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) {
    dir = fs::path(x) / "procspace";
  } else if (const char* h = std::getenv("HOME"); h && *h) {
    dir = fs::path(h) / ".cache" / "procspace";
  } else {
    dir = fs::temp_directory_path() / "procspace";
  }
  return (dir / fmt::format("textons-trees-{}-k{}-s{}-n{}-px{}{}.json", model("trees").spec().hash(),
                            o.textons.textons, o.textons.seed, o.texton_training_shapes, o.size,
                            o.front_supersample == 1 ? "" : fmt::format("-ss{}", o.front_supersample)))
      .string();
}

bool same_layout(const std::vector<FeatureBlock>& a, const std::vector<FeatureBlock>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(), [](const FeatureBlock& x, const FeatureBlock& y) {
    return x.name == y.name && x.offset == y.offset && x.size == y.size;
  });
}

bool uses_front_render(const std::string& model_name, const FeatureOptions& options) {
  const std::vector<std::string> known = model_names();
  const bool frontal =
      std::find(known.begin(), known.end(), model_name) != known.end() && model(model_name).frontal();
  return frontal && options.tree_features == TreeFeatures::kFrontRender;
}

std::vector<FeatureBlock> feature_layout(const std::string& model, const FeatureOptions& options) {
  const auto bins = static_cast<size_t>(options.shape_context.bins());
  std::vector<FeatureBlock> layout;
  if (!uses_front_render(model, options)) {
    for (int v = 0; v < options.views; ++v)
      layout.push_back({fmt::format("view{}.shape_context", v), static_cast<size_t>(v) * bins, bins});
  } else {
    layout.push_back({"front.shape_context", 0, bins});
    layout.push_back({"front.textons", bins, static_cast<size_t>(options.textons.textons)});
  }
  return layout;
}

void FeatureSource::validate(const std::string& model, size_t feature_dim) const {
  size_t width = 0;
  for (const FeatureBlock& b : layout) {
    if (b.offset != width)
      throw ValidationError(fmt::format("feature block '{}' starts at {}, expected {} (blocks back to back)",
                                        b.name, b.offset, width));
    width += b.size;
  }
  if (!layout.empty() && width != feature_dim)
    throw ValidationError(
        fmt::format("feature layout covers {} columns, there are {} features", width, feature_dim));
  if (!options) return;
  if (layout.empty()) throw ValidationError("feature options are given without a feature layout");
  try {
    options->validate();
  } catch (const Error& e) {
    throw ValidationError(fmt::format("feature options: {}", e.what()));
  }
  const std::vector<FeatureBlock> expected = feature_layout(model, *options);
  if (!same_layout(expected, layout))
    throw ValidationError(
        fmt::format("feature options give {} blocks of {} '{}' features, not the stored layout ({} "
                    "blocks starting with '{}')",
                    expected.size(), model, expected.front().name, layout.size(), layout.front().name));
}

json to_json(const FeatureOptions& o) {
  const ShapeContextOptions& sc = o.shape_context;
  const TextonOptions& t = o.textons;
  return {{"views", o.views},
          {"size", o.size},
          {"tree_features", tree_features_name(o.tree_features)},
          {"front_supersample", o.front_supersample},
          {"front_points", o.front_points},
          {"texton_training_shapes", o.texton_training_shapes},
          {"texton_dictionary", o.texton_dictionary},
          {"shape_context",
           {{"points", sc.points},
            {"radial_bins", sc.radial_bins},
            {"angular_bins", sc.angular_bins},
            {"inner_radius", sc.inner_radius},
            {"outer_radius", sc.outer_radius},
            {"threshold", sc.threshold}}},
          {"textons",
           {{"textons", t.textons},
            {"seed", t.seed},
            {"pixels_per_image", t.pixels_per_image},
            {"attempts", t.attempts},
            {"threshold", t.threshold}}}};
}

json to_json(const std::vector<FeatureBlock>& layout) {
  json blocks = json::array();
  for (const FeatureBlock& b : layout)
    blocks.push_back({{"name", b.name}, {"offset", b.offset}, {"size", b.size}});
  return blocks;
}

json to_json(const FeatureSource& source) {
  return {{"layout", to_json(source.layout)},
          {"options", source.options ? to_json(*source.options) : json(nullptr)}};
}

FeatureOptions feature_options_from_json(const json& j, const std::string& where) {
  FeatureOptions o;
  o.views = json_field<int>(j, "views", where);
  o.size = json_field<int>(j, "size", where);
  const auto tree = json_field<std::string>(j, "tree_features", where);
  if (tree != "front" && tree != "light-field")
    throw FormatError(fmt::format("{}: tree_features '{}' is not 'front' or 'light-field'", where, tree));
  o.tree_features = tree == "front" ? TreeFeatures::kFrontRender : TreeFeatures::kLightField;
  o.texton_training_shapes = json_field<int>(j, "texton_training_shapes", where);
  o.texton_dictionary = json_field<std::string>(j, "texton_dictionary", where);
  const json sc = json_field<json>(j, "shape_context", where);
  const std::string ws = where + " shape_context";
  o.shape_context.points = json_field<int>(sc, "points", ws);
  o.shape_context.radial_bins = json_field<int>(sc, "radial_bins", ws);
  o.shape_context.angular_bins = json_field<int>(sc, "angular_bins", ws);
  o.shape_context.inner_radius = json_field<double>(sc, "inner_radius", ws);
  o.shape_context.outer_radius = json_field<double>(sc, "outer_radius", ws);
  o.shape_context.threshold = json_field<int>(sc, "threshold", ws);
  // Written since 2026-12-17; earlier files were computed without anti-aliasing, with the views' points.
  o.front_supersample = j.contains("front_supersample") ? json_field<int>(j, "front_supersample", where) : 1;
  o.front_points =
      j.contains("front_points") ? json_field<int>(j, "front_points", where) : o.shape_context.points;
  const json t = json_field<json>(j, "textons", where);
  const std::string wt = where + " textons";
  o.textons.textons = json_field<int>(t, "textons", wt);
  o.textons.seed = json_field<uint64_t>(t, "seed", wt);
  o.textons.pixels_per_image = json_field<int>(t, "pixels_per_image", wt);
  o.textons.attempts = json_field<int>(t, "attempts", wt);
  o.textons.threshold = json_field<int>(t, "threshold", wt);
  return o;
}

std::vector<FeatureBlock> feature_layout_from_json(const json& j, const std::string& where) {
  if (!j.is_array()) throw FormatError(fmt::format("{}: the feature layout is not an array", where));
  std::vector<FeatureBlock> layout;
  for (const json& b : j)
    layout.push_back({json_field<std::string>(b, "name", where), json_field<size_t>(b, "offset", where),
                      json_field<size_t>(b, "size", where)});
  return layout;
}

FeatureSource feature_source_from_json(const json& j, const std::string& where) {
  FeatureSource source;
  source.layout = feature_layout_from_json(json_field<json>(j, "layout", where), where + " layout");
  const json options = json_field<json>(j, "options", where);
  if (!options.is_null()) source.options = feature_options_from_json(options, where + " options");
  return source;
}

}  // namespace procspace
