// Parameters of the Trees rule set: Weber & Penn 1995 made continuous as in Talton et al. 2008 section 6.1.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "procspace/models/procedural_model.hpp"

namespace procspace::trees {

inline constexpr int kLevels = 4;  // stem levels 0 (trunk) .. 3

// One stem level n (W&P nLength, nCurve, ...). Angles in degrees, as in the paper.
struct LevelParams {
  float length = 1, length_v = 0, taper = 1;
  float seg_splits = 0, split_angle = 0, split_angle_v = 0;
  float curve_res = 3, curve = 0, curve_back = 0, curve_v = 0;
  float branches = 0, down_angle = 0, down_angle_v = 0, down_angle_slope = 0;
  float rotate = 0, rotate_v = 0, rotate_alternate = 0;
};

struct TreeParams {
  float shape = 7, base_size = 0.4f, scale = 13, scale_v = 3, z_scale = 1, z_scale_v = 0;
  float ratio = 0.015f, ratio_power = 1.2f, flare = 0.6f, lobes = 5, lobe_depth = 0.07f;
  float attraction_up = 0.5f, levels = 3;
  float base_splits = 0, trunk_scale = 1, trunk_scale_v = 0;
  float leaf_count = 25, leaf_scale = 0.17f, leaf_scale_x = 1, leaf_shape = 0.5f, leaf_bend = 0.3f;
  float leaf_down_angle = 45, leaf_down_angle_v = 10, leaf_rotate = 77, leaf_rotate_v = 0;
  float leaf_petiole = 0.1f, leaf_scale_v = 0;
  float prune_ratio = 0, prune_width = 0.5f, prune_width_peak = 0.5f, prune_power_low = 0.5f,
        prune_power_high = 0.5f;
  std::array<LevelParams, kLevels> level{};
};

// The ordered spec (about 90 parameters; defaults = Weber & Penn's quaking aspen).
const ParamSpec& tree_spec();
// Raw values in spec order -> struct (no validation: the caller validates against tree_spec()).
TreeParams unpack(const Params& raw);
// A preset holding t under the spec's names; values outside a parameter's range are clamped to it (only
// sapling presets have such values).
Preset to_preset(const std::string& name, const std::string& description, TreeParams t);

// Weber & Penn's published species and Blender sapling's presets mapped onto the continuous parameters
// (trees_species.cpp); W&P's quaking aspen gives the spec's defaults.
const std::vector<Preset>& tree_presets();
TreeParams quaking_aspen();
// Species mixture and its weights (the per-parameter priors are in tree_spec()).
const DesignPrior& tree_design_prior();

}  // namespace procspace::trees
