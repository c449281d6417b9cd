// The Containers parameter table (Yumer et al. 2015: 72 parameters) with indices resolved at compile time,
// and the spec, presets and design prior made from it (containers_params.cpp).
#pragma once
#include <iterator>
#include <string_view>
#include <vector>

#include "procspace/models/procedural_model.hpp"

namespace procspace::containers {

inline constexpr double kPi = 3.14159265358979323846;

struct Entry {
  std::string_view name;
  double min, max, value;
  std::string_view description;
};

// Lengths in scene units (the vessel fits a box of about 1); fractions of the body height are marked.
inline constexpr Entry kEntries[] = {
    {"body.height", 0.25, 1.0, 0.6, "height of the vessel wall"},
    {"body.radius_bottom", 0.03, 0.5, 0.18, "profile radius at the bottom"},
    {"body.radius_lower", 0.03, 0.5, 0.26, "profile radius halfway between the bottom and the belly"},
    {"body.radius_middle", 0.03, 0.5, 0.28, "profile radius at the belly"},
    {"body.radius_upper", 0.03, 0.5, 0.22, "profile radius halfway between the belly and the top"},
    {"body.radius_top", 0.03, 0.5, 0.18, "profile radius at the top"},
    {"body.belly_height", 0.2, 0.8, 0.45, "height of the belly radius, fraction of the body height"},
    {"body.smoothness", 0.0, 1.0, 1.0,
     "0 = straight segments between profile radii, 1 = smooth cubic profile"},
    {"body.sides", 3.0, 8.0, 6.0, "sides of the polygonal cross-section (fractions blend two polygons)"},
    {"body.polygonality", 0.0, 1.0, 0.0, "cross-section from round (0) to polygonal (1)"},
    {"body.aspect", 0.5, 1.0, 1.0, "depth (z) to width (x) ratio of the cross-section"},
    {"body.rotation", 0.0, kPi / 3, 0.0, "rotation of the polygonal cross-section about +Y (radians)"},
    {"body.twist", -1.5, 1.5, 0.0, "cross-section rotation from bottom to top (radians)"},
    {"body.wall_thickness", 0.004, 0.04, 0.012, "thickness of the vessel wall"},
    {"body.floor_thickness", 0.005, 0.06, 0.02, "thickness of the vessel floor"},
    {"body.rib_count", 4.0, 24.0, 12.0, "number of vertical flutes (fractions blend two counts)"},
    {"body.rib_depth", 0.0, 0.08, 0.0, "depth of the vertical flutes, fraction of the radius"},
    {"body.bottom_round", 0.0, 1.0, 0.3, "rounding of the bottom edge"},

    {"rim.height", 0.002, 0.06, 0.015, "height of the lip above the wall"},
    {"rim.thickness", 0.0, 0.04, 0.006, "outward thickening of the lip"},
    {"rim.flare", 0.0, 0.1, 0.02, "outward flare of the lip edge"},
    {"rim.wave_amplitude", 0.0, 0.04, 0.0, "height of waves along the rim"},
    {"rim.wave_count", 2.0, 12.0, 6.0, "number of rim waves (fractions blend two counts)"},
    {"rim.spout", 0.0, 0.3, 0.0, "outward pull and lift of the lip opposite the first handle (a spout)"},

    {"panels.count", 0.0, 8.0, 0.0, "trapezoid panels per row (a fraction grows the last one in)"},
    {"panels.rows", 1.0, 2.0, 1.0, "rows of panels (a fraction grows the second row in)"},
    {"panels.width", 0.1, 0.9, 0.6, "bottom width of a panel, fraction of the spacing between panels"},
    {"panels.height", 0.05, 0.8, 0.35, "panel height, fraction of the body height"},
    {"panels.center", 0.1, 0.9, 0.5, "height of the panel rows' centre, fraction of the body height"},
    {"panels.row_spacing", 0.05, 0.5, 0.3, "distance between the two rows, fraction of the body height"},
    {"panels.taper", 0.3, 1.7, 1.0, "top width over bottom width of a panel (trapezoid)"},
    {"panels.depth", 0.002, 0.03, 0.008, "panel thickness"},
    {"panels.offset", 0.0, 0.04, 0.002, "gap between the panels and the wall"},
    {"panels.phase", 0.0, 1.0, 0.0, "rotation of the panels about +Y, fraction of their spacing"},
    {"panels.bulge", 0.0, 0.04, 0.0, "outward bulge of the panel centres"},
    {"panels.slant", -0.5, 0.5, 0.0, "sideways shift of a panel's top edge, fraction of its width"},

    {"rods.count", 0.0, 12.0, 0.0, "vertical rods around the body (a fraction grows the last one in)"},
    {"rods.radius", 0.003, 0.025, 0.008, "rod radius at the bottom"},
    {"rods.start", 0.0, 0.45, 0.0, "rod bottom, fraction of the body height"},
    {"rods.end", 0.55, 1.3, 1.0, "rod top, fraction of the body height"},
    {"rods.offset", 0.0, 0.08, 0.01, "gap between the rods and the wall"},
    {"rods.lean", -0.15, 0.25, 0.0, "outward displacement of the rod tops"},
    {"rods.twist", -1.0, 1.0, 0.0, "angle swept by a rod from bottom to top (radians)"},
    {"rods.follow", 0.0, 1.0, 1.0, "0 = straight rods, 1 = rods following the body profile"},
    {"rods.phase", 0.0, 1.0, 0.0, "rotation of the rods about +Y, fraction of their spacing"},
    {"rods.taper", 0.2, 1.0, 1.0, "rod radius at the top over the radius at the bottom"},
    {"rods.ring_thickness", 0.0, 0.02, 0.0, "radius of the hoops joining the rod ends (0 = none)"},

    {"base.depth", 0.0, 3.0, 1.0, "recursion depth of the fractal base (a fraction grows the next level in)"},
    {"base.width", 0.05, 0.4, 0.2, "half-width of the base plate"},
    {"base.height", 0.005, 0.08, 0.02, "height of the base plate"},
    {"base.scale_ratio", 0.3, 0.95, 0.6, "size of a child block, fraction of its subdivision cell"},
    {"base.height_ratio", 0.3, 1.5, 0.8, "height of a child block over its parent's"},
    {"base.taper", 0.4, 1.2, 1.0, "size of a block's lower face over its upper face (extrude scaling)"},
    {"base.spike", 0.0, 2.0, 0.5, "height of the pyramid ending each leaf block, over the block height"},
    {"base.spread", 0.0, 1.0, 0.3, "push of the child blocks towards their parent's corners"},
    {"base.rotation", 0.0, kPi / 2, 0.0, "rotation of the base about +Y (radians)"},

    {"handles.count", 0.0, 3.0, 2.0, "side handles (a fraction grows the last one in)"},
    {"handles.phase", 0.0, 1.0, 0.0, "rotation of the handles about +Y, fraction of their spacing"},
    {"handles.bottom", 0.05, 0.7, 0.35, "lower attachment height, fraction of the body height"},
    {"handles.span", 0.1, 0.9, 0.45, "upper minus lower attachment height, fraction of the body height"},
    {"handles.reach", 0.02, 0.3, 0.1, "how far a handle stands out from the wall"},
    {"handles.thickness", 0.005, 0.04, 0.015, "handle cross-section radius, in the handle's plane"},
    {"handles.width", 0.5, 3.0, 1.0, "handle cross-section width over thickness (strap handles > 1)"},
    {"handles.droop", -0.5, 0.5, 0.0, "vertical shift of the handle's bulge, fraction of its span"},
    {"handles.bail_thickness", 0.0, 0.025, 0.0, "radius of the bail arching over the top (none below 0.01)"},
    {"handles.bail_height", 0.05, 0.5, 0.25, "height of the bail above the top"},
    {"handles.bail_angle", 0.0, kPi, 0.0, "direction of the bail's plane about +Y (radians)"},

    {"lid.size", 0.0, 1.2, 0.0, "lid size relative to the rim (none below 0.5)"},
    {"lid.height", 0.02, 0.4, 0.12, "lid height at size 1"},
    {"lid.dome", 0.0, 1.0, 1.0, "lid shape from cone (0) to dome (1)"},
    {"lid.knob", 0.0, 0.06, 0.02, "radius of the knob on the lid at size 1"},
    {"lid.lift", 0.0, 0.1, 0.0, "gap between the rim and the lid"},
};
inline constexpr size_t kParamCount = std::size(kEntries);
static_assert(kParamCount == 72, "Yumer et al. 2015: the Containers set has 72 parameters");

constexpr size_t find_entry(std::string_view name) {
  for (size_t i = 0; i < kParamCount; ++i)
    if (kEntries[i].name == name) return i;
  return kParamCount;
}
// Index of a parameter, resolved at compile time (an unknown name does not compile).
consteval size_t at(std::string_view name) {
  if (find_entry(name) == kParamCount) throw "unknown container parameter";
  return find_entry(name);
}

const ParamSpec& containers_spec();
// Checked against containers_spec() when first built: a bad preset fails at registration.
const std::vector<Preset>& containers_presets();
const DesignPrior& containers_design_prior();

}  // namespace procspace::containers
