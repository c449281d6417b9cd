// How shape features are computed (FeatureOptions), the layout of blocks they give, and the JSON form of both
// that datasets and bundles store (docs/FORMATS.md "Feature source"): the one description of feature options.
#pragma once
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "procspace/features/shape_context.hpp"
#include "procspace/features/textons.hpp"
#include "procspace/models/error.hpp"

namespace procspace {

// How Trees are described: the paper's 2D path (front render) or, as for Containers, the 3D light field.
enum class TreeFeatures { kFrontRender, kLightField };

struct FeatureOptions {
  int views = 10;  // light-field views (Chen et al.: 10 of the 20 dodecahedron vertices), in [1, 10]
  int size = 128;  // silhouette / render side in pixels, in [16, 256]
  ShapeContextOptions shape_context;
  TextonOptions textons;
  // For a frontal model (ProceduralModel::frontal, Trees): its front render, or the light field.
  TreeFeatures tree_features = TreeFeatures::kFrontRender;
  // The front render's anti-aliasing (front_render's supersample, 1..4) and its silhouette's shape-context
  // points (the light field's views keep shape_context.points). 1 and 100 before 2026-12-17: a 0.1% move of
  // every parameter moved a tree by 0.10 of its distance to random trees, of which 2 x and 300 points remove
  // 40% (docs/DESIGN_PRIOR.md "Fourth round"); files without these fields read 1 and shape_context.points.
  int front_supersample = 2;
  int front_points = 300;
  int texton_training_shapes = 24;  // random trees (seeds textons.seed + i) whose renders train the textons
  // The Trees texton dictionary JSON: read if it exists and was learned with these options and the current
  // Trees spec, else learned and written there. Empty: default_texton_dictionary_path(*this).
  std::string texton_dictionary;
  // false for options read from a file (a bundle's): nothing is written, a named texton_dictionary that is
  // missing or learned otherwise is an error, a missing default cache is learned in memory only. Not stored.
  bool write_texton_dictionary = true;

  void validate() const;  // throws Error naming the bad field
};

// $PROCSPACE_CACHE_DIR, else $XDG_CACHE_HOME/procspace, else $HOME/.cache/procspace, else the temp dir;
// the file name holds the Trees spec hash, texton count, seed, training shapes and render size.
std::string default_texton_dictionary_path(const FeatureOptions& options);

// One named block of the feature vector, e.g. {"view3.shape_context", 180, 60}.
struct FeatureBlock {
  std::string name;
  size_t offset = 0;
  size_t size = 0;
};
bool same_layout(const std::vector<FeatureBlock>& a, const std::vector<FeatureBlock>& b);

// Whether `model`'s features are its front render's: a frontal registered model (Trees) unless the options
// ask for the light field. A name that is no registered model (synthetic test data) is not frontal.
bool uses_front_render(const std::string& model, const FeatureOptions& options);
// The layout of make_feature_extractor(model, options), without building it: "view<i>.shape_context"
// blocks of shape_context.bins() (i = 0..views-1), or for the front render "front.shape_context" (bins())
// then "front.textons" (textons.textons).
std::vector<FeatureBlock> feature_layout(const std::string& model, const FeatureOptions& options);

// How the feature columns of a dataset or a bundle were computed, so they can be computed again.
struct FeatureSource {
  std::vector<FeatureBlock> layout{};       // the extractor's blocks; empty when unknown (synthetic)
  std::optional<FeatureOptions> options{};  // options that give `layout`; unset when unknown
  // Throws ValidationError: blocks not back to back from 0, layout width != feature_dim, options without a
  // layout, options invalid or giving another layout for `model` (feature_layout).
  void validate(const std::string& model, size_t feature_dim) const;
};

// JSON: {"layout": [{"name", "offset", "size"}, ...], "options": {...} or null}; every option is written
// but write_texton_dictionary. The readers throw FormatError naming `where` and the field.
nlohmann::json to_json(const FeatureOptions& options);
nlohmann::json to_json(const std::vector<FeatureBlock>& layout);
nlohmann::json to_json(const FeatureSource& source);
FeatureOptions feature_options_from_json(const nlohmann::json& j, const std::string& where);
std::vector<FeatureBlock> feature_layout_from_json(const nlohmann::json& j, const std::string& where);
FeatureSource feature_source_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace procspace
