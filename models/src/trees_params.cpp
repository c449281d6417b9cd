#include "trees_params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

#include "prior_table.hpp"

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
};

// The stems' priors, level by level: a row per key with its range {lo, hi} and absent probability at levels
// 0..3 (levels below first_level have no such parameter: {}).
using enum ParamPrior::Kind;
struct LevelPrior {
  std::string_view key;
  Kind kind;
  int first_level;
  PriorRange range[kLevels];
  double absent[kLevels];
  double absent_value;
};
constexpr LevelPrior kLevelPriors[] = {
    {"length", kUniform, 0, {{0.6, 1.2}, {0.15, 0.8}, {0.15, 0.8}, {0.1, 0.5}}, {0, 0, 0, 0}, kNone},
    {"length_v", kUniform, 0, {{0, 0.1}, {0, 0.2}, {0, 0.2}, {0, 0.2}}, {0, 0, 0, 0}, kNone},
    {"taper", kUniform, 0, {{0.8, 1}, {0.8, 1}, {0.8, 1}, {0.8, 1}}, {0, 0, 0, 0}, kNone},
    {"seg_splits",
     kUniform,
     0,
     {{0.05, 0.4}, {0.05, 0.5}, {0.05, 0.5}, {0.05, 0.3}},
     {0.6, 0.5, 0.6, 0.8},
     kNone},
    {"split_angle", kUniform, 0, {{0, 40}, {0, 40}, {0, 40}, {0, 40}}, {0, 0, 0, 0}, kNone},
    {"split_angle_v", kUniform, 0, {{0, 15}, {0, 20}, {0, 20}, {0, 20}}, {0, 0, 0, 0}, kNone},
    {"curve_res", kCount, 0, {{3, 12}, {3, 12}, {2, 10}, {1, 5}}, {0, 0, 0, 0}, kNone},
    {"curve", kUniform, 0, {{-20, 20}, {-60, 60}, {-60, 60}, {-40, 40}}, {0, 0, 0, 0}, kNone},
    {"curve_back", kUniform, 0, {{-20, 20}, {-60, 60}, {-60, 60}, {-40, 40}}, {0.6, 0.6, 0.6, 0.7}, 0},
    {"curve_v", kUniform, 0, {{0, 40}, {0, 80}, {0, 100}, {0, 60}}, {0, 0, 0, 0}, kNone},
    {"branches", kCount, 1, {{}, {10, 60}, {5, 35}, {3, 20}}, {0, 0, 0, 0}, kNone},
    {"down_angle", kUniform, 1, {{}, {20, 110}, {20, 80}, {20, 80}}, {0, 0, 0, 0}, kNone},
    {"down_angle_v", kUniform, 1, {{}, {0, 40}, {0, 30}, {0, 30}}, {0, 0, 0, 0}, kNone},
    {"down_angle_slope", kUniform, 1, {{}, {-60, 10}, {-30, 10}, {-30, 10}}, {0, 0, 0, 0}, kNone},
    {"rotate_alternate", kUniform, 1, {{}, {0, 1}, {0, 1}, {0, 1}}, {0, 0.7, 0.7, 0.7}, kNone},
    {"rotate_v", kUniform, 1, {{}, {0, 30}, {0, 30}, {0, 30}}, {0, 0, 0, 0}, kNone},
};

}  // namespace

const ParamSpec& tree_spec() {
  static const ParamSpec spec = [] {
    TreeParams aspen = quaking_aspen();
    std::vector<Param> params;
    visit(aspen, [&](const char* name, double lo, double hi, const char* desc, float& v) {
      params.push_back({name, lo, hi, static_cast<double>(v), desc});
    });
    apply_priors(params, kPriors);
    for (const LevelPrior& row : kLevelPriors)
      for (int n = row.first_level; n < kLevels; ++n) {
        const std::string name = fmt::format("level{}.{}", n, row.key);
        const PriorRange r = row.range[n];
        const PriorEntry entry{name, row.kind, r.lo, r.hi, row.absent[n], row.absent_value};
        apply_priors(params, {&entry, 1});
      }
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

Preset to_preset(const std::string& name, const std::string& description, TreeParams t) {
  Preset preset{name, description, {}};
  visit(t, [&](const char* key, double lo, double hi, const char*, float& v) {
    preset.values[key] = std::clamp(static_cast<double>(v), lo, hi);
  });
  return preset;
}

// Most draws start from the species; jitter 0.03 left 1.7% more of those bare (leaf area < 1% of the crown's,
// 3000 draws) than 0.02.
const DesignPrior& tree_design_prior() {
  static const DesignPrior prior{.preset_weight = 0.85, .blend = 0.5, .redraw = 0.05, .jitter = 0.02};
  return prior;
}

}  // namespace procspace::trees
