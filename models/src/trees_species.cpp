// Tree species as presets: Weber & Penn 1995's table and Blender sapling's presets (models/data/
// trees_species.json) mapped onto the continuous parameters of trees_params.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "model_data.hpp"
#include "procspace/models/error.hpp"
#include "procspace/models/json_read.hpp"
#include "trees_params.hpp"

namespace procspace::trees {
namespace {

// One species as Weber & Penn 1995 (Table 1) give it, with their sign conventions; arrays are levels 0..3.
struct WeberPenn {
  std::string name, description;
  float shape, base_size, scale, scale_v, levels, ratio, ratio_power, lobes, lobe_depth, flare;
  float scale0, scale0_v, base_splits, attraction_up;
  float leaves, leaf_scale, leaf_scale_x, leaf_bend;
  float prune_ratio, prune_width, prune_width_peak, prune_power_low, prune_power_high;
  std::array<float, 4> length, length_v, taper, seg_splits, split_angle, split_angle_v, curve_res, curve,
      curve_back, curve_v, down_angle, down_angle_v, rotate, rotate_v, branches;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(WeberPenn, name, description, shape, base_size, scale, scale_v, levels,
                                   ratio, ratio_power, lobes, lobe_depth, flare, scale0, scale0_v,
                                   base_splits, attraction_up, leaves, leaf_scale, leaf_scale_x, leaf_bend,
                                   prune_ratio, prune_width, prune_width_peak, prune_power_low,
                                   prune_power_high, length, length_v, taper, seg_splits, split_angle,
                                   split_angle_v, curve_res, curve, curve_back, curve_v, down_angle,
                                   down_angle_v, rotate, rotate_v, branches)

// An azimuth step in [0, 360) folded into [0, 180]: x and 360 - x give mirror-image phyllotaxis.
float mirrored(float rotate) {
  return rotate <= 180.0f ? rotate : 360.0f - rotate;
}

// W&P -> continuous parameters (Talton 2008: every sign-dependent mode becomes its own parameter).
TreeParams from_weber_penn(const WeberPenn& w) {
  TreeParams p;
  p.shape = w.shape;
  p.base_size = w.base_size;
  p.scale = w.scale;
  p.scale_v = w.scale_v;
  p.levels = w.levels;
  p.ratio = w.ratio;
  p.ratio_power = w.ratio_power;
  p.lobes = w.lobes;
  p.lobe_depth = w.lobe_depth;
  p.flare = w.flare;
  p.trunk_scale = w.scale0;
  p.trunk_scale_v = w.scale0_v;
  p.base_splits = w.base_splits;
  p.attraction_up = w.attraction_up;
  p.leaf_count = w.leaves;
  p.leaf_scale = w.leaf_scale;
  p.leaf_scale_x = w.leaf_scale_x;
  p.leaf_bend = w.leaf_bend;
  p.prune_ratio = w.prune_ratio;
  p.prune_width = w.prune_width;
  p.prune_width_peak = w.prune_width_peak;
  p.prune_power_low = w.prune_power_low;
  p.prune_power_high = w.prune_power_high;
  // Leaves are W&P level `Levels`; its column holds their angles (level 3 when Levels = 4).
  const int leaf_level = std::min(static_cast<int>(w.levels), 3);
  p.leaf_down_angle = w.down_angle[leaf_level];
  p.leaf_down_angle_v = std::abs(w.down_angle_v[leaf_level]);
  p.leaf_rotate = mirrored(std::fmod(w.rotate[leaf_level] + 360.0f, 360.0f));
  p.leaf_rotate_v = w.rotate_v[leaf_level];
  for (int n = 0; n < kLevels; ++n) {
    LevelParams& l = p.level[n];
    l.length = w.length[n];
    l.length_v = w.length_v[n];
    l.taper = std::min(w.taper[n], 1.0f);
    l.seg_splits = w.seg_splits[n];
    l.split_angle = w.split_angle[n];
    l.split_angle_v = w.split_angle_v[n];
    l.curve_res = std::max(w.curve_res[n], 1.0f);
    // W&P bends Curve over the whole stem if CurveBack = 0, else Curve over the first half and CurveBack
    // over the second; ours bends curve/2 then curve/2 + curve_back, which reproduces both modes.
    l.curve = w.curve_back[n] == 0 ? w.curve[n] : 2 * w.curve[n];
    l.curve_back = w.curve_back[n] == 0 ? 0 : w.curve_back[n] - w.curve[n];
    l.curve_v = std::abs(w.curve_v[n]);  // negative CurveV (helix mode) is dropped
    l.branches = w.branches[n];
    l.down_angle = w.down_angle[n];
    l.down_angle_v = std::max(w.down_angle_v[n], 0.0f);
    l.down_angle_slope = std::min(w.down_angle_v[n], 0.0f);
    // Negative nRotate: children alternate at +-|nRotate|, 2 (180 + nRotate) degrees apart (mirrored).
    l.rotate = w.rotate[n] >= 0 ? mirrored(w.rotate[n]) : 0;
    l.rotate_alternate = w.rotate[n] >= 0 ? 0 : mirrored(std::fmod(2 * (180 + w.rotate[n]), 360.0f)) / 180;
    l.rotate_v = w.rotate_v[n];
  }
  return p;
}

// One species as a preset of Blender's sapling add-on (Blender 2.8+, add_curve_sapling/presets/*.py) gives
// it, under its key names (camelCase -> snake_case); arrays are levels 0..3.
struct Sapling {
  std::string name, description;
  float shape;  // 0..7; a custom shape 8 is replaced by its least-squares nearest blend of ours (see table)
  float base_size, scale, scale_v, levels, ratio, ratio_power, root_flare, scale0, scale_v0, base_splits;
  std::array<float, 4> attract_up;
  float leaves, leaf_scale, leaf_scale_x, leaf_scale_v, leaf_down_angle, leaf_down_angle_v, leaf_rotate,
      leaf_rotate_v;
  bool horz_leaves, prune;
  float prune_ratio, prune_width, prune_width_peak, prune_power_low, prune_power_high;
  std::array<float, 4> length, length_v, taper, seg_splits, split_angle, split_angle_v, curve_res, curve,
      curve_back, curve_v, down_angle, down_angle_v, rotate, rotate_v, branches;
  bool old_down_angle;  // useOldDownAngle: W&P's down-angle modes (else positive downAngleV is the slope)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Sapling, name, description, shape, base_size, scale, scale_v, levels,
                                   ratio, ratio_power, root_flare, scale0, scale_v0, base_splits, attract_up,
                                   leaves, leaf_scale, leaf_scale_x, leaf_scale_v, leaf_down_angle,
                                   leaf_down_angle_v, leaf_rotate, leaf_rotate_v, horz_leaves, prune,
                                   prune_ratio, prune_width, prune_width_peak, prune_power_low,
                                   prune_power_high, length, length_v, taper, seg_splits, split_angle,
                                   split_angle_v, curve_res, curve, curve_back, curve_v, down_angle,
                                   down_angle_v, rotate, rotate_v, branches, old_down_angle)

// Sapling -> W&P -> continuous parameters. Keys with no counterpart (shapeS, baseSize_s, splitHeight,
// attractOut, leafDist, leafShape, leafangle, taperCrown, branchDist, splitBias, radiusTweak) are dropped.
TreeParams from_sapling(const Sapling& s) {
  WeberPenn w{
      s.name, s.description, s.shape, s.base_size, s.scale, s.scale_v, s.levels, s.ratio, s.ratio_power, 0,
      0,                 // sapling has no trunk lobes
      s.root_flare - 1,  // rootFlare multiplies the base radius: W&P's 1 + Flare at the base
      s.scale0, s.scale_v0, s.base_splits,
      0,  // attraction_up: below
      std::abs(s.leaves), s.leaf_scale,
      // A fan of |leaves| leaflets at each tip (leaves < 0) reads as one palmate leaf |leaves| times wider.
      s.leaves < 0 ? std::min(1.0f, -s.leaves * s.leaf_scale_x) : s.leaf_scale_x,
      s.horz_leaves ? 0.6f : 0.0f,     // "leaves face upwards": W&P aspen's LeafBend (sapling's bend is 0)
      s.prune ? s.prune_ratio : 0.0f,  // pruning is off in every sapling preset
      s.prune_width, s.prune_width_peak, s.prune_power_low, s.prune_power_high, s.length, s.length_v, s.taper,
      s.seg_splits, s.split_angle, s.split_angle_v, s.curve_res, s.curve, s.curve_back, s.curve_v,
      s.down_angle, s.down_angle_v, s.rotate, s.rotate_v, s.branches};
  for (int n = 1; n < kLevels; ++n) {
    const float a = s.down_angle[n], v = s.down_angle_v[n];
    if (s.old_down_angle) continue;
    // Positive: downAngle at the crown base to downAngle - V at the top; W&P's slope (A - 5V/8, -5V/8) has
    // the same ends (sapling's aspen 110, 80 is W&P's 60, -50). Negative: random +-|V|, W&P's positive.
    w.down_angle[n] = v > 0 ? a - 0.625f * v : a;
    w.down_angle_v[n] = v > 0 ? -0.625f * v : -v;
  }
  TreeParams p = from_weber_penn(w);
  // Ours bends only levels >= 2 towards +Y: the mean of attractUp over those levels (two-level trees: level
  // 1's, which then bends nothing but keeps the species' tendency in blends).
  const int levels = static_cast<int>(s.levels);
  float attract = 0;
  for (int n = 2; n < levels; ++n) attract += s.attract_up[n] / static_cast<float>(levels - 2);
  p.attraction_up = levels > 2 ? attract : s.attract_up[1];
  for (int n = 0; n < kLevels; ++n) {  // sapling bends curve/2, then curve/2 + curveBack: ours exactly
    p.level[n].curve = s.curve[n];
    p.level[n].curve_back = s.curve_back[n];
    // Sapling flips the sign of its random bend every segment, so its stems wiggle about a straight line;
    // ours drift: a fifth of curveV gives about the same spread of tip offsets (simulated: 0.18-0.28 for
    // curveRes 16..3).
    p.level[n].curve_v = s.curve_v[n] / 5;
  }
  // Sapling's leaves have their own angles; a positive leafDownAngleV slopes the angle along the stem
  // (ours has no slope: the same range, A - V .. A, drawn at random).
  const float lv = s.leaf_down_angle_v;
  p.leaf_down_angle = lv > 0 ? s.leaf_down_angle - 0.5f * lv : s.leaf_down_angle;
  p.leaf_down_angle_v = lv > 0 ? 0.5f * lv : -lv;
  p.leaf_rotate = mirrored(s.leaf_rotate);
  p.leaf_rotate_v = s.leaf_rotate_v;
  p.leaf_scale_v = s.leaf_scale_v;
  return p;
}

Preset to_preset(const WeberPenn& w, const std::function<void(TreeParams&)>& adjust = {}) {
  TreeParams t = from_weber_penn(w);
  if (adjust) adjust(t);
  return trees::to_preset(w.name, w.description, t);
}
Preset to_preset(const Sapling& s) {
  return trees::to_preset(s.name, s.description, from_sapling(s));
}

// models/data/trees_species.json. "weber_penn": the species values of Weber & Penn 1995, Table 1, as
// reproduced in Blender's "sapling" add-on presets (blender-addons add_curve_sapling/presets/{quaking_aspen,
// black_tupelo,ca_black_oak,weeping_willow}.py); Lobes, LobeDepth, Flare, 0Taper and LeafBend (absent there)
// from the paper's table as reproduced in friggog/tree-gen ch_trees/parametric/tree_params/*.py; palm, not in
// W&P: friggog/tree-gen ch_trees/parametric/tree_params/palm.py (0Taper 2.15 clamped to 1).
// "sapling": Blender 2.8+ sapling presets (Debian's blender package, add_curve_sapling/presets/), values as
// stored. Custom shapes (shape 8, customShape = crown base, middle, middle height, top) are replaced by the
// blend of our envelopes nearest in least squares: douglas_fir (0.5, 1, 0.35, 0.1) -> 1.47, japanese_maple
// (0.7, 1, 0.2, 0.8) -> 2.79, small_pine (0.9, 1, 0.2, 0.2) -> 2.17, white_birch (0.7, 1, 0.3, 0.59) -> 2.61.
// Clamped to our ranges (to_preset): douglas_fir scale 35 -> 25, scaleV 15 -> 10; japanese_maple's leaves -5
// (a fan at each tip) become 5 along the stem; small_maple branches[1] 110 -> 100; small_pine leaves 500 ->
// 160, leafScaleX 0.02 -> 0.05. willow.py predates the newer keys, which take sapling's defaults
// (leafDownAngle 45, leafDownAngleV 10, leafRotate 137.5, horzLeaves, useOldDownAngle off).
template <typename Species>
std::vector<Species> species_table(const char* key) {
  constexpr const char* kSource = "models/data/trees_species.json";
  const nlohmann::json doc = parse_json(std::string(model_data::trees_species), kSource);
  try {
    return doc.at(key).get<std::vector<Species>>();
  } catch (const nlohmann::json::exception& e) {
    throw FormatError(fmt::format("{}: '{}': {}", kSource, key, e.what()));
  }
}

const std::vector<WeberPenn>& weber_penn_species() {
  static const std::vector<WeberPenn> species = species_table<WeberPenn>("weber_penn");
  return species;
}

}  // namespace

TreeParams quaking_aspen() {
  for (const WeberPenn& w : weber_penn_species())
    if (w.name == "quaking_aspen") return from_weber_penn(w);
  throw FormatError("models/data/trees_species.json: no quaking_aspen in 'weber_penn'");
}

const std::vector<Preset>& tree_presets() {
  static const std::vector<Preset> presets = [] {
    const std::map<std::string, std::function<void(TreeParams&)>> adjust = {
        // Three levels: the leaves hang on the long drooping level-2 shoots (W&P's fourth level, short twigs
        // thinned by the stem budget, left the crown bare); more and wider leaves fill the curtain.
        {"weeping_willow",
         [](TreeParams& t) {
           t.levels = 3;
           t.leaf_count = 40;
           t.leaf_scale = 0.2f;
           t.leaf_scale_x = 0.3f;
         }},
        // Palm leaflets sit on both sides of the frond, facing sideways.
        {"palm",
         [](TreeParams& t) {
           t.leaf_down_angle = 70;
           t.leaf_down_angle_v = 5;
           t.leaf_rotate = 180;
           t.leaf_rotate_v = 0;
         }},
    };
    std::vector<Preset> out;
    for (const WeberPenn& w : weber_penn_species()) {
      const auto it = adjust.find(w.name);
      out.push_back(to_preset(w, it == adjust.end() ? nullptr : it->second));
    }
    for (const Sapling& s : species_table<Sapling>("sapling")) out.push_back(to_preset(s));
    return out;
  }();
  return presets;
}

}  // namespace procspace::trees
