#include "trees_params.hpp"

#include "prior_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <string_view>

#include "procspace/models/error.hpp"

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
    // Negative nRotate: children alternate at +-|nRotate|, 2 (180 + nRotate) degrees apart (mirrored).
    l.rotate = w.rotate[n] >= 0 ? mirrored(w.rotate[n]) : 0;
    l.rotate_alternate = w.rotate[n] >= 0 ? 0 : mirrored(std::fmod(2 * (180 + w.rotate[n]), 360.0f)) / 180;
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

// One species as a preset of Blender's sapling add-on (Blender 2.8+, add_curve_sapling/presets/*.py) gives
// it, under its key names (camelCase -> snake_case); arrays are levels 0..3.
struct Sapling {
  const char* name;
  const char* description;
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

// Blender 2.8+ sapling presets (Debian's blender package, add_curve_sapling/presets/), values as stored.
// Custom shapes (shape 8, customShape = crown base, middle, middle height, top) are replaced by the blend of
// our envelopes nearest in least squares: douglas_fir (0.5, 1, 0.35, 0.1) -> 1.47, japanese_maple
// (0.7, 1, 0.2, 0.8) -> 2.79, small_pine (0.9, 1, 0.2, 0.2) -> 2.17, white_birch (0.7, 1, 0.3, 0.59) -> 2.61.
// Clamped to our ranges (to_preset): douglas_fir scale 35 -> 25, scaleV 15 -> 10; japanese_maple's leaves -5
// (a fan at each tip) become 5 along the stem; small_maple branches[1] 110 -> 100; small_pine leaves 500 ->
// 160, leafScaleX 0.02 -> 0.05. willow.py predates the newer keys, which take sapling's defaults
// (leafDownAngle 45, leafDownAngleV 10, leafRotate 137.5, horzLeaves, useOldDownAngle off).
const Sapling kDouglasFir{
    .name = "douglas_fir",
    .description = "Douglas fir (Pseudotsuga menziesii), Blender sapling preset douglas_fir.py",
    .shape = 1.47f,
    .base_size = 0.33f,
    .scale = 35,
    .scale_v = 15,
    .levels = 4,
    .ratio = 0.015f,
    .ratio_power = 1.2f,
    .root_flare = 1.3f,
    .scale0 = 1,
    .scale_v0 = 0.1f,
    .base_splits = 0,
    .attract_up = {0, 0.35f, 0.25f, 0.15f},
    .leaves = 25,
    .leaf_scale = 0.17f,
    .leaf_scale_x = 1,
    .leaf_scale_v = 0,
    .leaf_down_angle = 45,
    .leaf_down_angle_v = 10,
    .leaf_rotate = 137.5f,
    .leaf_rotate_v = 0,
    .horz_leaves = true,
    .prune = false,
    .prune_ratio = 1,
    .prune_width = 0.4f,
    .prune_width_peak = 0.6f,
    .prune_power_low = 0.001f,
    .prune_power_high = 0.5f,
    .length = {1, 0.2f, 0.55f, 0.45f},
    .length_v = {0, 0.1f, 0.25f, 0.25f},
    .taper = {1, 1, 1, 1},
    .seg_splits = {0, 0.35f, 0.6f, 0},
    .split_angle = {0, 12, 18, 0},
    .split_angle_v = {0, 0, 0, 0},
    .curve_res = {12, 4, 3, 2},
    .curve = {0, 20, -10, 0},
    .curve_back = {0, 0, 0, 0},
    .curve_v = {40, 30, 15, 10},
    .down_angle = {90, 130, 45, 45},
    .down_angle_v = {0, 30, 10, 10},
    .rotate = {99.5f, 137.5f, -45, -60},
    .rotate_v = {15, 0, 15, 45},
    .branches = {0, 75, 16, 10},
    .old_down_angle = false};

const Sapling kJapaneseMaple{
    .name = "japanese_maple",
    .description = "Japanese maple (Acer palmatum), Blender sapling preset japanese_maple.py",
    .shape = 2.79f,
    .base_size = 0.4f,
    .scale = 6,
    .scale_v = 2,
    .levels = 4,
    .ratio = 0.02f,
    .ratio_power = 1.25f,
    .root_flare = 1,
    .scale0 = 1,
    .scale_v0 = 0.1f,
    .base_splits = 2,
    .attract_up = {0, -0.35f, -0.2f, 0},
    .leaves = -5,
    .leaf_scale = 0.17f,
    .leaf_scale_x = 0.2f,
    .leaf_scale_v = 0,
    .leaf_down_angle = 45,
    .leaf_down_angle_v = 10,
    .leaf_rotate = 137.5f,
    .leaf_rotate_v = 0,
    .horz_leaves = true,
    .prune = false,
    .prune_ratio = 1,
    .prune_width = 0.4f,
    .prune_width_peak = 0.6f,
    .prune_power_low = 0.001f,
    .prune_power_high = 0.5f,
    .length = {1, 0.3f, 0.5f, 0.2f},
    .length_v = {0, 0, 0, 0},
    .taper = {1, 1, 1, 1},
    .seg_splits = {0.25f, 0.4f, 0.5f, 0},
    .split_angle = {15, 20, 25, 0},
    .split_angle_v = {5, 5, 0, 0},
    .curve_res = {16, 5, 3, 1},
    .curve = {0, -20, -20, 0},
    .curve_back = {0, 0, 0, 0},
    .curve_v = {400, 150, 100, 0},
    .down_angle = {90, 90, 30, 30},
    .down_angle_v = {0, 90, 15, 10},
    .rotate = {99.5f, 137.5f, 137.5f, 137.5f},
    .rotate_v = {15, 0, 0, 0},
    .branches = {0, 50, 10, 16},
    .old_down_angle = false};

const Sapling kSmallPine{.name = "small_pine",
                         .description = "Small pine (Pinus), Blender sapling preset small_pine.py",
                         .shape = 2.17f,
                         .base_size = 0.068f,
                         .scale = 4,
                         .scale_v = 1,
                         .levels = 3,
                         .ratio = 0.02f,
                         .ratio_power = 1,
                         .root_flare = 1,
                         .scale0 = 1,
                         .scale_v0 = 0.1f,
                         .base_splits = 0,
                         .attract_up = {2, 0, 0.5f, 0.5f},
                         .leaves = 500,
                         .leaf_scale = 0.2f,
                         .leaf_scale_x = 0.02f,
                         .leaf_scale_v = 0.1f,
                         .leaf_down_angle = 65,
                         .leaf_down_angle_v = 55,
                         .leaf_rotate = 137.5f,
                         .leaf_rotate_v = 30,
                         .horz_leaves = false,
                         .prune = false,
                         .prune_ratio = 1,
                         .prune_width = 0.4f,
                         .prune_width_peak = 0.6f,
                         .prune_power_low = 0.001f,
                         .prune_power_high = 0.5f,
                         .length = {1, 0.32f, 0.75f, 0.45f},
                         .length_v = {0, 0.15f, 0.25f, 0},
                         .taper = {1, 1, 1, 1},
                         .seg_splits = {0, 0.3f, 0.4f, 0},
                         .split_angle = {0, 22, 25, 0},
                         .split_angle_v = {0, 5, 0, 0},
                         .curve_res = {8, 5, 3, 1},
                         .curve = {0, -40, -30, 0},
                         .curve_back = {0, 0, 0, 0},
                         .curve_v = {100, 100, 100, 0},
                         .down_angle = {90, 110, 45, 45},
                         .down_angle_v = {0, 42, 10, 10},
                         .rotate = {99.5f, 137.5f, -90, 137.5f},
                         .rotate_v = {15, 0, 0, 0},
                         .branches = {0, 36, 7, 10},
                         .old_down_angle = false};

const Sapling kWhiteBirch{
    .name = "white_birch",
    .description = "White birch (Betula papyrifera), Blender sapling preset white_birch.py",
    .shape = 2.61f,
    .base_size = 0.35f,
    .scale = 12,
    .scale_v = 2,
    .levels = 3,
    .ratio = 0.02f,
    .ratio_power = 1.4f,
    .root_flare = 1.15f,
    .scale0 = 1,
    .scale_v0 = 0.1f,
    .base_splits = 2,
    .attract_up = {0, -1, -0.65f, 0},
    .leaves = 16,
    .leaf_scale = 0.2f,
    .leaf_scale_x = 0.5f,
    .leaf_scale_v = 0.25f,
    .leaf_down_angle = 45,
    .leaf_down_angle_v = 10,
    .leaf_rotate = 137.5f,
    .leaf_rotate_v = 0,
    .horz_leaves = true,
    .prune = false,
    .prune_ratio = 1,
    .prune_width = 0.31f,
    .prune_width_peak = 0.5f,
    .prune_power_low = 0.001f,
    .prune_power_high = 0.1f,
    .length = {1, 0.33f, 0.375f, 0.45f},
    .length_v = {0.05f, 0.2f, 0.35f, 0},
    .taper = {1, 1, 1, 1},
    .seg_splits = {0.35f, 0.35f, 0.35f, 0},
    .split_angle = {12, 18, 16, 0},
    .split_angle_v = {2, 2, 0, 0},
    .curve_res = {10, 8, 3, 1},
    .curve = {0, -30, -25, 0},
    .curve_back = {0, -5, 0, 0},
    .curve_v = {100, 80, 80, 0},
    .down_angle = {90, 60, 50, 45},
    .down_angle_v = {0, 25, 30, 10},
    .rotate = {137.5f, 137.5f, 137.5f, 137.5f},
    .rotate_v = {0, 0, 0, 0},
    .branches = {0, 60, 30, 10},
    .old_down_angle = false};

const Sapling kCallistemon{.name = "callistemon",
                           .description = "Bottlebrush (Callistemon), Blender sapling preset callistemon.py",
                           .shape = 7,
                           .base_size = 0.3f,
                           .scale = 5,
                           .scale_v = 2,
                           .levels = 2,
                           .ratio = 0.015f,
                           .ratio_power = 1.2f,
                           .root_flare = 1,
                           .scale0 = 1,
                           .scale_v0 = 0.1f,
                           .base_splits = 3,
                           .attract_up = {3.5f, -1.8998f, 0, 0},
                           .leaves = 150,
                           .leaf_scale = 0.4f,
                           .leaf_scale_x = 0.2f,
                           .leaf_scale_v = 0.15f,
                           .leaf_down_angle = 30,
                           .leaf_down_angle_v = -10,
                           .leaf_rotate = 137.5f,
                           .leaf_rotate_v = 15,
                           .horz_leaves = true,
                           .prune = false,
                           .prune_ratio = 0.75f,
                           .prune_width = 0.34f,
                           .prune_width_peak = 0.5f,
                           .prune_power_low = 0.001f,
                           .prune_power_high = 0.5f,
                           .length = {0.8f, 0.6f, 0.5f, 0.1f},
                           .length_v = {0, 0.1f, 0, 0},
                           .taper = {1, 1, 1, 1},
                           .seg_splits = {0.1f, 0.5f, 0.2f, 0},
                           .split_angle = {18, 18, 22, 0},
                           .split_angle_v = {5, 5, 5, 0},
                           .curve_res = {8, 5, 3, 1},
                           .curve = {0, -15, 0, 0},
                           .curve_back = {0, 0, 0, 0},
                           .curve_v = {20, 50, 75, 0},
                           .down_angle = {0, 26.21f, 52.56f, 30},
                           .down_angle_v = {0, 10, 10, 10},
                           .rotate = {99.5f, 137.5f, 137.5f, 137.5f},
                           .rotate_v = {15, 0, 0, 0},
                           .branches = {0, 55, 10, 1},
                           .old_down_angle = true};

const Sapling kSmallMaple{.name = "small_maple",
                          .description = "Small maple (Acer), Blender sapling preset small_maple.py",
                          .shape = 7,
                          .base_size = 0.28f,
                          .scale = 8,
                          .scale_v = 2,
                          .levels = 3,
                          .ratio = 0.02f,
                          .ratio_power = 1.2f,
                          .root_flare = 1,
                          .scale0 = 1,
                          .scale_v0 = 0.2f,
                          .base_splits = 1,
                          .attract_up = {-0.5f, -0.7f, 0, 0},
                          .leaves = 32,
                          .leaf_scale = 0.18f,
                          .leaf_scale_x = 0.65f,
                          .leaf_scale_v = 0.2f,
                          .leaf_down_angle = 45,
                          .leaf_down_angle_v = 10,
                          .leaf_rotate = 137.5f,
                          .leaf_rotate_v = 0,
                          .horz_leaves = true,
                          .prune = false,
                          .prune_ratio = 1,
                          .prune_width = 0.4f,
                          .prune_width_peak = 0.6f,
                          .prune_power_low = 0.001f,
                          .prune_power_high = 0.5f,
                          .length = {1, 0.46f, 0.45f, 0.45f},
                          .length_v = {0, 0.03f, 0.15f, 0},
                          .taper = {1, 1, 1, 1},
                          .seg_splits = {0.45f, 0.5f, 0.8f, 0},
                          .split_angle = {8, 18, 18, 0},
                          .split_angle_v = {2, 5, 5, 0},
                          .curve_res = {8, 5, 3, 1},
                          .curve = {0, 30, 0, 0},
                          .curve_back = {0, -30, -20, 0},
                          .curve_v = {10, 35, 35, 0},
                          .down_angle = {90, 48, 45, 45},
                          .down_angle_v = {0, 48, 10, 10},
                          .rotate = {99.5f, 137.5f, 137.5f, 137.5f},
                          .rotate_v = {15, 0, 0, 0},
                          .branches = {0, 110, 18, 10},
                          .old_down_angle = false};

const Sapling kWillow{
    .name = "willow",
    .description =
        "Willow (Salix): W&P weeping willow values with two levels, Blender sapling preset willow.py",
    .shape = 3,
    .base_size = 0.05f,
    .scale = 15,
    .scale_v = 5,
    .levels = 2,
    .ratio = 0.03f,
    .ratio_power = 2,
    .root_flare = 1,
    .scale0 = 1,
    .scale_v0 = 0,
    .base_splits = 2,
    .attract_up = {-3, -3, -3, -3},
    .leaves = 15,
    .leaf_scale = 0.12f,
    .leaf_scale_x = 0.2f,
    .leaf_scale_v = 0,
    .leaf_down_angle = 45,
    .leaf_down_angle_v = 10,
    .leaf_rotate = 137.5f,
    .leaf_rotate_v = 0,
    .horz_leaves = true,
    .prune = false,
    .prune_ratio = 1,
    .prune_width = 0.4f,
    .prune_width_peak = 0.6f,
    .prune_power_low = 0.001f,
    .prune_power_high = 0.5f,
    .length = {0.8f, 0.5f, 1.5f, 0.1f},
    .length_v = {0, 0.1f, 0, 0},
    .taper = {1, 1, 1, 1},
    .seg_splits = {0.1f, 0.2f, 0.2f, 0},
    .split_angle = {3, 30, 45, 0},
    .split_angle_v = {0, 10, 20, 0},
    .curve_res = {8, 16, 12, 1},
    .curve = {0, 40, 0, 0},
    .curve_back = {20, 80, 0, 0},
    .curve_v = {120, 90, 0, 0},
    .down_angle = {0, 20, 30, 20},
    .down_angle_v = {0, 10, 10, 10},
    .rotate = {0, -120, -120, 140},
    .rotate_v = {0, 30, 30, 0},
    .branches = {0, 25, 10, 300},
    .old_down_angle = false};

// Values outside a parameter's range are clamped to it (only sapling presets have such values).
Preset to_preset(const char* name, const char* description, TreeParams t) {
  Preset preset{name, description, {}};
  visit(t, [&](const char* key, double lo, double hi, const char*, float& v) {
    preset.values[key] = std::clamp(static_cast<double>(v), lo, hi);
  });
  return preset;
}
Preset to_preset(const WeberPenn& w, const std::function<void(TreeParams&)>& adjust = {}) {
  TreeParams t = from_weber_penn(w);
  if (adjust) adjust(t);
  return to_preset(w.name, w.description, t);
}
Preset to_preset(const Sapling& s) {
  return to_preset(s.name, s.description, from_sapling(s));
}

// The design prior (issue 12). Leaf area over the crown's, about leaves.count x (leaves.scale /
// tree.scale)^2, decides between a bare tree and a leaf blob, so both sizes are log-uniform over narrow
// ranges; counts lean to integers in the species' ranges, bends are moderate, and optional parts (base
// splits, lobes, clones, pruning, leaves) are absent with the given probability. Free draws then show trunk,
// branches and leaves.
using Kind = ParamPrior::Kind;
constexpr PriorEntry kPriors[] = {
    {"tree.base_size", Kind::kUniform, 0.05, 0.6, 0, kNone},
    {"tree.scale", Kind::kLogUniform, 8, 16, 0, kNone},
    {"tree.scale_v", Kind::kUniform, 0, 2, 0, kNone},
    {"tree.z_scale", Kind::kUniform, 0.8, 1.25, 0, kNone},
    {"tree.z_scale_v", Kind::kUniform, 0, 0.1, 0, kNone},
    {"tree.ratio", Kind::kLogUniform, 0.01, 0.035, 0, kNone},
    {"tree.ratio_power", Kind::kUniform, 1, 2, 0, kNone},
    {"tree.flare", Kind::kUniform, 0, 1.2, 0, kNone},
    {"tree.lobes", Kind::kCount, 2, 9, 0, kNone},
    {"tree.lobe_depth", Kind::kUniform, 0.02, 0.12, 0.5, kNone},
    {"tree.attraction_up", Kind::kUniform, -3, 1.5, 0, kNone},
    {"tree.levels", Kind::kCount, 2, 4, 0, kNone},  // rounded: 2, 3, 4 in 25%, 50%, 25%
    {"trunk.base_splits", Kind::kCount, 1, 3, 0.65, kNone},
    {"trunk.scale", Kind::kUniform, 0.7, 1.5, 0, kNone},
    {"trunk.scale_v", Kind::kUniform, 0, 0.3, 0, kNone},
    {"leaves.count", Kind::kLogUniform, 20, 100, 0.03, kNone},
    {"leaves.scale", Kind::kLogUniform, 0.08, 0.2, 0, kNone},
    {"leaves.scale_x", Kind::kUniform, 0.35, 1, 0, kNone},
    {"leaves.down_angle", Kind::kUniform, 20, 80, 0, kNone},
    {"leaves.down_angle_v", Kind::kUniform, 0, 30, 0, kNone},
    {"leaves.rotate_v", Kind::kUniform, 0, 40, 0, kNone},
    {"leaves.petiole", Kind::kUniform, 0, 0.3, 0, kNone},
    {"leaves.scale_v", Kind::kUniform, 0, 0.3, 0, kNone},
    {"prune.ratio", Kind::kUniform, 0.3, 1, 0.75, kNone},
    {"prune.width", Kind::kUniform, 0.3, 1, 0, kNone},
    {"level0.length", Kind::kUniform, 0.6, 1.2, 0, kNone},
    {"level0.length_v", Kind::kUniform, 0, 0.1, 0, kNone},
    {"level0.taper", Kind::kUniform, 0.8, 1, 0, kNone},
    {"level0.seg_splits", Kind::kUniform, 0.05, 0.4, 0.6, kNone},
    {"level0.split_angle", Kind::kUniform, 0, 40, 0, kNone},
    {"level0.split_angle_v", Kind::kUniform, 0, 15, 0, kNone},
    {"level0.curve_res", Kind::kCount, 3, 12, 0, kNone},
    {"level0.curve", Kind::kUniform, -20, 20, 0, kNone},
    {"level0.curve_back", Kind::kUniform, -20, 20, 0.6, 0},
    {"level0.curve_v", Kind::kUniform, 0, 40, 0, kNone},
    {"level1.length", Kind::kUniform, 0.15, 0.8, 0, kNone},
    {"level1.length_v", Kind::kUniform, 0, 0.2, 0, kNone},
    {"level1.taper", Kind::kUniform, 0.8, 1, 0, kNone},
    {"level1.seg_splits", Kind::kUniform, 0.05, 0.5, 0.5, kNone},
    {"level1.split_angle", Kind::kUniform, 0, 40, 0, kNone},
    {"level1.split_angle_v", Kind::kUniform, 0, 20, 0, kNone},
    {"level1.curve_res", Kind::kCount, 3, 12, 0, kNone},
    {"level1.curve", Kind::kUniform, -60, 60, 0, kNone},
    {"level1.curve_back", Kind::kUniform, -60, 60, 0.6, 0},
    {"level1.curve_v", Kind::kUniform, 0, 80, 0, kNone},
    {"level1.branches", Kind::kCount, 10, 60, 0, kNone},
    {"level1.down_angle", Kind::kUniform, 20, 110, 0, kNone},
    {"level1.down_angle_v", Kind::kUniform, 0, 40, 0, kNone},
    {"level1.down_angle_slope", Kind::kUniform, -60, 10, 0, kNone},
    {"level1.rotate_alternate", Kind::kUniform, 0, 1, 0.7, kNone},
    {"level1.rotate_v", Kind::kUniform, 0, 30, 0, kNone},
    {"level2.length", Kind::kUniform, 0.15, 0.8, 0, kNone},
    {"level2.length_v", Kind::kUniform, 0, 0.2, 0, kNone},
    {"level2.taper", Kind::kUniform, 0.8, 1, 0, kNone},
    {"level2.seg_splits", Kind::kUniform, 0.05, 0.5, 0.6, kNone},
    {"level2.split_angle", Kind::kUniform, 0, 40, 0, kNone},
    {"level2.split_angle_v", Kind::kUniform, 0, 20, 0, kNone},
    {"level2.curve_res", Kind::kCount, 2, 10, 0, kNone},
    {"level2.curve", Kind::kUniform, -60, 60, 0, kNone},
    {"level2.curve_back", Kind::kUniform, -60, 60, 0.6, 0},
    {"level2.curve_v", Kind::kUniform, 0, 100, 0, kNone},
    {"level2.branches", Kind::kCount, 5, 35, 0, kNone},
    {"level2.down_angle", Kind::kUniform, 20, 80, 0, kNone},
    {"level2.down_angle_v", Kind::kUniform, 0, 30, 0, kNone},
    {"level2.down_angle_slope", Kind::kUniform, -30, 10, 0, kNone},
    {"level2.rotate_alternate", Kind::kUniform, 0, 1, 0.7, kNone},
    {"level2.rotate_v", Kind::kUniform, 0, 30, 0, kNone},
    {"level3.length", Kind::kUniform, 0.1, 0.5, 0, kNone},
    {"level3.length_v", Kind::kUniform, 0, 0.2, 0, kNone},
    {"level3.taper", Kind::kUniform, 0.8, 1, 0, kNone},
    {"level3.seg_splits", Kind::kUniform, 0.05, 0.3, 0.8, kNone},
    {"level3.split_angle", Kind::kUniform, 0, 40, 0, kNone},
    {"level3.split_angle_v", Kind::kUniform, 0, 20, 0, kNone},
    {"level3.curve_res", Kind::kCount, 1, 5, 0, kNone},
    {"level3.curve", Kind::kUniform, -40, 40, 0, kNone},
    {"level3.curve_back", Kind::kUniform, -40, 40, 0.7, 0},
    {"level3.curve_v", Kind::kUniform, 0, 60, 0, kNone},
    {"level3.branches", Kind::kCount, 3, 20, 0, kNone},
    {"level3.down_angle", Kind::kUniform, 20, 80, 0, kNone},
    {"level3.down_angle_v", Kind::kUniform, 0, 30, 0, kNone},
    {"level3.down_angle_slope", Kind::kUniform, -30, 10, 0, kNone},
    {"level3.rotate_alternate", Kind::kUniform, 0, 1, 0.7, kNone},
    {"level3.rotate_v", Kind::kUniform, 0, 30, 0, kNone},
};

}  // namespace

const ParamSpec& tree_spec() {
  static const ParamSpec spec = [] {
    TreeParams aspen = from_weber_penn(kQuakingAspen);
    std::vector<Param> params;
    visit(aspen, [&](const char* name, double lo, double hi, const char* desc, float& v) {
      params.push_back({name, lo, hi, static_cast<double>(v), desc});
    });
    apply_priors(params, kPriors);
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

// Most draws start from the species; jitter 0.03 left 1.7% more of those bare (leaf area < 1% of the crown's,
// 3000 draws) than 0.02.
const DesignPrior& tree_design_prior() {
  static const DesignPrior prior{.preset_weight = 0.85, .blend = 0.5, .redraw = 0.05, .jitter = 0.02};
  return prior;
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
    for (const Sapling* s :
         {&kDouglasFir, &kJapaneseMaple, &kSmallPine, &kWhiteBirch, &kCallistemon, &kSmallMaple, &kWillow})
      out.push_back(to_preset(*s));
    return out;
  }();
  return presets;
}

}  // namespace procspace::trees
