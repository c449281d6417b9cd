#include "trees_params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

namespace procspace::trees {
namespace {

// Upper ends of the per-level ranges: about twice the largest of Weber & Penn's species, so that a step of
// 1e-3 of the range moves a tree little (a child of level n grows in over one unit of level{n}.branches).
constexpr std::array<double, kLevels> kMaxLength{1.5, 1.2, 1.6, 1.0};
constexpr std::array<double, kLevels> kMaxBranches{0, 100, 150, 300};

// Calls f(name, min, max, description, slot) for every parameter, in spec order.
template <typename F>
void visit(TreeParams& p, F&& f) {
  f("tree.shape", 0, 7, "crown envelope: W&P shapes 0..7 (conical .. tend flame), blended between integers",
    p.shape);
  f("tree.base_size", 0, 0.95, "bare fraction of the trunk below the first branch", p.base_size);
  f("tree.scale", 2, 25, "tree size in metres (W&P Scale)", p.scale);
  f("tree.scale_v", 0, 10, "size variation, drawn from the tree's seed", p.scale_v);
  f("tree.z_scale", 0.5, 1.5, "vertical stretch of the whole tree", p.z_scale);
  f("tree.z_scale_v", 0, 0.5, "vertical stretch variation", p.z_scale_v);
  f("tree.ratio", 0.005, 0.06, "trunk radius / trunk length", p.ratio);
  f("tree.ratio_power", 0.5, 2.5, "child radius = parent radius * (child/parent length)^ratio_power",
    p.ratio_power);
  f("tree.flare", 0, 2, "widening of the trunk base", p.flare);
  f("tree.lobes", 0, 10, "lobes of the trunk cross-section (blended between integers)", p.lobes);
  f("tree.lobe_depth", 0, 0.3, "depth of the trunk lobes", p.lobe_depth);
  f("tree.attraction_up", -4, 4, "bending of stems of level >= 2 towards +Y (negative: downwards)",
    p.attraction_up);
  f("tree.levels", 1, 4, "stem levels; fractional part grows the deepest level in (Talton 2008 6.1)",
    p.levels);
  f("trunk.base_splits", 0, 4, "clones of the trunk at the base height (fractional: last one grows in)",
    p.base_splits);
  f("trunk.scale", 0.5, 2, "trunk radius multiplier (W&P 0Scale)", p.trunk_scale);
  f("trunk.scale_v", 0, 0.5, "trunk radius variation (W&P 0ScaleV)", p.trunk_scale_v);
  f("leaves.count", 0, 160, "leaves per stem of the deepest level", p.leaf_count);
  f("leaves.scale", 0.02, 1, "leaf length in metres", p.leaf_scale);
  f("leaves.scale_x", 0.05, 1.5, "leaf width / leaf length", p.leaf_scale_x);
  f("leaves.shape", 0.2, 0.8, "position of the widest point along the leaf (0.5: elliptic)", p.leaf_shape);
  f("leaves.bend", 0, 1, "turning of the leaf faces towards the sky", p.leaf_bend);
  f("leaves.down_angle", 0, 180, "angle between leaf and stem", p.leaf_down_angle);
  f("leaves.down_angle_v", 0, 60, "random variation of the leaf angle", p.leaf_down_angle_v);
  f("leaves.rotate", 0, 180, "azimuth between successive leaves (x and 360 - x are mirror images)",
    p.leaf_rotate);
  f("leaves.rotate_v", 0, 180, "random variation of the leaf azimuth", p.leaf_rotate_v);
  f("leaves.petiole", 0, 0.5, "leaf stalk length / leaf length", p.leaf_petiole);
  f("leaves.scale_v", 0, 0.5, "random leaf size variation", p.leaf_scale_v);
  f("prune.ratio", 0, 1, "blend between unpruned (0) and fully pruned (1) stems", p.prune_ratio);
  f("prune.width", 0.1, 1.5, "pruning envelope radius / tree scale", p.prune_width);
  f("prune.width_peak", 0.05, 0.95, "height fraction of the envelope's widest point, from the top",
    p.prune_width_peak);
  f("prune.power_low", 0.001, 2, "envelope curvature above the peak", p.prune_power_low);
  f("prune.power_high", 0.001, 2, "envelope curvature below the peak", p.prune_power_high);
  for (int n = 0; n < kLevels; ++n) {
    LevelParams& l = p.level[n];
    const std::string pre = fmt::format("level{}.", n);
    const auto g = [&](const char* key, double lo, double hi, const char* desc, float& slot) {
      f((pre + key).c_str(), lo, hi, desc, slot);
    };
    g("length", n == 0 ? 0.2 : 0, kMaxLength[n],
      n == 0 ? "trunk length / tree scale" : "maximum stem length relative to the parent", l.length);
    g("length_v", 0, 0.5, "stem length variation", l.length_v);
    g("taper", 0, 1, "radius reduction from base to tip (1: cone)", l.taper);
    g("seg_splits", 0, 1, "expected clones per split site (each grows in past its own threshold)",
      l.seg_splits);
    g("split_angle", 0, 90, "angle between a stem and its clone", l.split_angle);
    g("split_angle_v", 0, 45, "split angle variation", l.split_angle_v);
    g("curve_res", 1, 16, "number of random bends along the stem (frequency of the curve_v noise)",
      l.curve_res);
    g("curve", -180, 180, "bend over the stem; first half bends curve/2", l.curve);
    g("curve_back", -180, 180, "extra bend of the second half", l.curve_back);
    g("curve_v", 0, 250, "random bending", l.curve_v);
    if (n == 0) continue;
    g("branches", 0, kMaxBranches[n], "stems of this level per parent (fractional: the last one grows in)",
      l.branches);
    g("down_angle", 0, 180, "angle from the parent's direction", l.down_angle);
    g("down_angle_v", 0, 90, "random down-angle variation", l.down_angle_v);
    g("down_angle_slope", -90, 90, "down-angle change from crown top to bottom (W&P negative nDownAngleV)",
      l.down_angle_slope);
    g("rotate", 0, 180, "azimuth between successive children (x and 360 - x are mirror images)", l.rotate);
    g("rotate_v", 0, 180, "random azimuth variation", l.rotate_v);
    g("rotate_alternate", 0, 1, "extra half-turn fraction on every other child (W&P negative nRotate)",
      l.rotate_alternate);
  }
}

// One species as Weber & Penn 1995 (Table 1) give it, with their sign conventions; arrays are levels 0..3.
struct WeberPenn {
  const char* name;
  const char* description;
  float shape, base_size, scale, scale_v, levels, ratio, ratio_power, lobes, lobe_depth, flare;
  float scale0, scale0_v, base_splits, attraction_up;
  float leaves, leaf_scale, leaf_scale_x, leaf_bend;
  float prune_ratio, prune_width, prune_width_peak, prune_power_low, prune_power_high;
  std::array<float, 4> length, length_v, taper, seg_splits, split_angle, split_angle_v, curve_res, curve,
      curve_back, curve_v, down_angle, down_angle_v, rotate, rotate_v, branches;
};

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
    // Negative nRotate: children alternate by 2 (180 + nRotate) degrees.
    l.rotate = w.rotate[n] >= 0 ? mirrored(w.rotate[n]) : 0;
    l.rotate_alternate = w.rotate[n] >= 0 ? 0 : std::clamp(2 * (180 + w.rotate[n]) / 180, 0.0f, 1.0f);
    l.rotate_v = w.rotate_v[n];
  }
  return p;
}

// Species values of Weber & Penn 1995, Table 1, as reproduced in Blender's "sapling" add-on presets
// (blender-addons add_curve_sapling/presets/{quaking_aspen,black_tupelo,ca_black_oak,weeping_willow}.py);
// Lobes, LobeDepth, Flare, 0Taper and LeafBend (absent there) from the paper's table as reproduced in
// friggog/tree-gen ch_trees/parametric/tree_params/*.py.
const WeberPenn kQuakingAspen{"quaking_aspen",
                              "Quaking aspen (Populus tremuloides), Weber & Penn 1995 Table 1",
                              7,
                              0.4f,
                              13,
                              3,
                              3,
                              0.015f,
                              1.2f,
                              5,
                              0.07f,
                              0.6f,
                              1,
                              0.2f,
                              0,
                              0.5f,
                              25,
                              0.17f,
                              1,
                              0.6f,
                              0,
                              0.5f,
                              0.5f,
                              0.5f,
                              0.5f,
                              {1, 0.3f, 0.6f, 0},
                              {0, 0, 0, 0},
                              {1, 1, 1, 1},
                              {0, 0, 0, 0},
                              {0, 0, 0, 0},
                              {0, 0, 0, 0},
                              {3, 5, 3, 1},
                              {0, -40, -40, 0},
                              {0, 0, 0, 0},
                              {20, 50, 75, 0},
                              {0, 60, 45, 45},
                              {0, -50, 10, 10},
                              {0, 140, 140, 77},
                              {0, 0, 0, 0},
                              {0, 50, 30, 10}};
const WeberPenn kBlackTupelo{"black_tupelo",
                             "Black tupelo (Nyssa sylvatica), Weber & Penn 1995 Table 1",
                             4,
                             0.2f,
                             23,
                             5,
                             4,
                             0.015f,
                             1.3f,
                             3,
                             0.1f,
                             1.0f,
                             1,
                             0,
                             0,
                             0.5f,
                             6,
                             0.3f,
                             0.5f,
                             0.3f,
                             0,
                             0.5f,
                             0.5f,
                             0.5f,
                             0.5f,
                             {1, 0.3f, 0.6f, 0.4f},
                             {0, 0.05f, 0.1f, 0},
                             {1, 1, 1, 1},
                             {0, 0, 0, 0},
                             {0, 0, 0, 0},
                             {0, 0, 0, 0},
                             {10, 10, 10, 1},
                             {0, 0, -10, 0},
                             {0, 0, 0, 0},
                             {40, 90, 150, 0},
                             {0, 60, 30, 45},
                             {0, -40, 10, 10},
                             {0, 140, 140, 140},
                             {0, 0, 0, 0},
                             {0, 50, 25, 12}};
const WeberPenn kCaliforniaBlackOak{"california_black_oak",
                                    "California black oak (Quercus kelloggii), Weber & Penn 1995 Table 1",
                                    2,
                                    0.05f,
                                    10,
                                    10,
                                    3,
                                    0.018f,
                                    1.3f,
                                    5,
                                    0.1f,
                                    1.2f,
                                    1,
                                    0,
                                    2,
                                    0.8f,
                                    25,
                                    0.12f,
                                    0.66f,
                                    0.3f,
                                    0,
                                    0.5f,
                                    0.5f,
                                    0.5f,
                                    0.5f,
                                    {1, 0.8f, 0.2f, 0.4f},
                                    {0, 0.1f, 0.05f, 0},
                                    {0.95f, 1, 1, 1},
                                    {0.4f, 0.2f, 0.1f, 0},
                                    {10, 10, 10, 0},
                                    {0, 10, 10, 0},
                                    {8, 10, 3, 1},
                                    {0, 40, 0, 0},
                                    {0, -70, 0, 0},
                                    {90, 150, -30, 0},
                                    {0, 30, 45, 45},
                                    {0, -30, 10, 10},
                                    {0, 80, 140, 140},
                                    {0, 0, 0, 0},
                                    {0, 40, 120, 0}};
const WeberPenn kWeepingWillow{"weeping_willow",
                               "Weeping willow (Salix babylonica), Weber & Penn 1995 Table 1",
                               3,
                               0.05f,
                               15,
                               5,
                               4,
                               0.03f,
                               2,
                               9,
                               0.03f,
                               0.75f,
                               1,
                               0,
                               2,
                               -3,
                               15,
                               0.12f,
                               0.2f,
                               0.3f,
                               1,
                               0.4f,
                               0.6f,
                               0.001f,
                               0.5f,
                               {0.8f, 0.5f, 1.5f, 0.1f},
                               {0, 0.1f, 0, 0},
                               {1, 1, 1, 1},
                               {0.1f, 0.2f, 0.2f, 0},
                               {3, 30, 45, 0},
                               {0, 10, 20, 0},
                               {8, 16, 12, 1},
                               {0, 40, 0, 0},
                               {20, 80, 0, 0},
                               {120, 90, 0, 0},
                               {0, 20, 30, 20},
                               {0, 10, 10, 10},
                               {0, -120, -120, 140},
                               {0, 30, 30, 0},
                               {0, 25, 10, 300}};
// Not in W&P: friggog/tree-gen ch_trees/parametric/tree_params/palm.py (0Taper 2.15 clamped to 1).
const WeberPenn kPalm{"palm",
                      "Palm (friggog/tree-gen palm preset in W&P parameters)",
                      3,
                      0.95f,
                      14,
                      3,
                      2,
                      0.015f,
                      2,
                      0,
                      0,
                      0.3f,
                      1,
                      0,
                      0,
                      -3,
                      150,
                      0.8f,
                      0.12f,
                      0,
                      0,
                      0.5f,
                      0.5f,
                      0.5f,
                      0.5f,
                      {1, 0.3f, 0, 0},
                      {0, 0.02f, 0, 0},
                      {1, 1, 1, 1},
                      {0, 0, 0, 0},
                      {0, 0, 0, 0},
                      {0, 0, 0, 0},
                      {12, 9, 1, 1},
                      {20, 40, 0, 0},
                      {-10, 0, 0, 0},
                      {10, 20, 0, 0},
                      {0, 60, 50, 0},
                      {0, -80, -75, 0},
                      {0, 120, -120, 0},
                      {0, 60, 20, 0},
                      {0, 25, 0, 0}};

Preset to_preset(const WeberPenn& w, const std::function<void(TreeParams&)>& adjust = {}) {
  TreeParams t = from_weber_penn(w);
  if (adjust) adjust(t);
  Preset preset{w.name, w.description, {}};
  visit(t, [&](const char* name, double, double, const char*, float& v) { preset.values[name] = v; });
  return preset;
}

}  // namespace

const ParamSpec& tree_spec() {
  static const ParamSpec spec = [] {
    TreeParams aspen = from_weber_penn(kQuakingAspen);
    std::vector<Param> params;
    visit(aspen, [&](const char* name, double lo, double hi, const char* desc, float& v) {
      params.push_back({name, lo, hi, static_cast<double>(v), desc});
    });
    return ParamSpec(std::move(params));
  }();
  return spec;
}

TreeParams unpack(const Params& raw) {
  TreeParams p;
  size_t i = 0;
  visit(p, [&](const char*, double, double, const char*, float& v) { v = static_cast<float>(raw.at(i++)); });
  return p;
}

const std::vector<Preset>& tree_presets() {
  static const std::vector<Preset> presets = [] {
    std::vector<Preset> out;
    out.push_back(to_preset(kQuakingAspen));
    out.push_back(to_preset(kBlackTupelo));
    out.push_back(to_preset(kCaliforniaBlackOak));
    // Three levels: the leaves hang on the long drooping level-2 shoots (W&P's fourth level, short twigs
    // thinned by the stem budget, left the crown bare); more and wider leaves fill the curtain.
    out.push_back(to_preset(kWeepingWillow, [](TreeParams& t) {
      t.levels = 3;
      t.leaf_count = 40;
      t.leaf_scale = 0.2f;
      t.leaf_scale_x = 0.3f;
    }));
    // Palm leaflets sit on both sides of the frond, facing sideways.
    out.push_back(to_preset(kPalm, [](TreeParams& t) {
      t.leaf_down_angle = 70;
      t.leaf_down_angle_v = 5;
      t.leaf_rotate = 180;
      t.leaf_rotate_v = 0;
    }));
    return out;
  }();
  return presets;
}

}  // namespace procspace::trees
