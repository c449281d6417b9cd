// The Containers rule set (Yumer et al. 2015, "Procedural models used in the experiments"): a generalized-
// cylinder vessel with trapezoid panels on its walls, vertical rods, a fractal base grown with extrude /
// subdivide / pyramid operators, handles, a bail and a lid. 72 parameters, fixed tessellation.
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string_view>

#include "containers_mesh.hpp"
#include "prior_table.hpp"
#include "procspace/models/geometry.hpp"
#include "registry.hpp"

namespace procspace {
namespace {

using containers::add_swept_loop;
using containers::add_swept_solid;
using containers::append_section;
using Eigen::Vector3f;

constexpr double kPi = 3.14159265358979323846;
constexpr float kPiF = static_cast<float>(kPi);

struct Entry {
  std::string_view name;
  double min, max, value;
  std::string_view description;
};

// Lengths in scene units (the vessel fits a box of about 1); fractions of the body height are marked.
constexpr Entry kEntries[] = {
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
constexpr size_t kParamCount = std::size(kEntries);

// The design prior (issue 12): optional parts are absent with the given probability, counts lean to
// integers, thicknesses are log-uniform; a free draw then has a coherent handful of parts, rarely all.
using Kind = ParamPrior::Kind;
constexpr PriorEntry kPriors[] = {
    {"body.radius_bottom", Kind::kUniform, 0.08, 0.4, 0, kNone},
    {"body.radius_lower", Kind::kUniform, 0.08, 0.4, 0, kNone},
    {"body.radius_middle", Kind::kUniform, 0.08, 0.4, 0, kNone},
    {"body.radius_upper", Kind::kUniform, 0.06, 0.4, 0, kNone},
    {"body.radius_top", Kind::kUniform, 0.05, 0.4, 0, kNone},
    {"body.smoothness", Kind::kUniform, kNone, kNone, 0.5, 1.0},
    {"body.sides", Kind::kCount, kNone, kNone, 0, kNone},
    {"body.polygonality", Kind::kUniform, 0.5, 1.0, 0.6, kNone},
    {"body.aspect", Kind::kUniform, 0.65, 1.0, 0.7, 1.0},
    {"body.twist", Kind::kUniform, -0.8, 0.8, 0.8, 0.0},
    {"body.wall_thickness", Kind::kLogUniform, kNone, kNone, 0, kNone},
    {"body.floor_thickness", Kind::kLogUniform, kNone, kNone, 0, kNone},
    {"body.rib_count", Kind::kCount, 6, 24, 0, kNone},
    {"body.rib_depth", Kind::kUniform, 0.01, 0.06, 0.75, kNone},
    {"rim.height", Kind::kLogUniform, 0.004, 0.04, 0, kNone},
    {"rim.thickness", Kind::kUniform, 0.0, 0.02, 0, kNone},
    {"rim.flare", Kind::kUniform, 0.0, 0.04, 0, kNone},
    {"rim.wave_amplitude", Kind::kUniform, 0.005, 0.03, 0.8, kNone},
    {"rim.wave_count", Kind::kCount, 3, 10, 0, kNone},
    {"rim.spout", Kind::kUniform, 0.1, 0.3, 0.85, kNone},
    {"panels.count", Kind::kCount, 2, 8, 0.7, kNone},
    {"panels.rows", Kind::kCount, kNone, kNone, 0.6, kNone},
    {"panels.depth", Kind::kLogUniform, kNone, kNone, 0, kNone},
    {"panels.bulge", Kind::kUniform, kNone, kNone, 0.6, kNone},
    {"panels.slant", Kind::kUniform, -0.3, 0.3, 0.7, 0.0},
    {"rods.count", Kind::kCount, 3, 12, 0.7, kNone},
    {"rods.radius", Kind::kLogUniform, kNone, kNone, 0, kNone},
    {"rods.twist", Kind::kUniform, kNone, kNone, 0.6, 0.0},
    {"rods.offset", Kind::kUniform, 0.0, 0.03, 0, kNone},
    {"rods.lean", Kind::kUniform, -0.05, 0.1, 0.6, 0.0},
    {"rods.ring_thickness", Kind::kUniform, 0.006, 0.016, 0.5, kNone},
    {"base.depth", Kind::kCount, 1, 3, 0.45, kNone},
    {"base.width", Kind::kLogUniform, 0.06, 0.3, 0, kNone},
    {"base.height", Kind::kLogUniform, kNone, kNone, 0, kNone},
    {"handles.count", Kind::kCount, 1, 3, 0.5, kNone},
    {"handles.thickness", Kind::kLogUniform, 0.008, 0.03, 0, kNone},
    {"handles.droop", Kind::kUniform, -0.3, 0.3, 0, kNone},
    {"handles.bail_thickness", Kind::kUniform, 0.011, 0.022, 0.85, kNone},
    {"lid.size", Kind::kUniform, 0.9, 1.1, 0.8, kNone},
    {"lid.lift", Kind::kUniform, kNone, kNone, 0.7, kNone},
};

static_assert(kParamCount == 72, "Yumer et al. 2015: the Containers set has 72 parameters");

// Index of a parameter, resolved at compile time (an unknown name does not compile).
// The settings of each optional part, idle while the part is absent (ParamPrior::needs).
constexpr std::pair<std::string_view, std::string_view> kNeeds[] = {
    {"body.sides", "body.polygonality"},
    {"body.rotation", "body.polygonality"},
    {"body.rib_count", "body.rib_depth"},
    {"rim.wave_count", "rim.wave_amplitude"},
    {"panels.rows", "panels.count"},
    {"panels.width", "panels.count"},
    {"panels.height", "panels.count"},
    {"panels.center", "panels.count"},
    {"panels.row_spacing", "panels.rows"},
    {"panels.taper", "panels.count"},
    {"panels.depth", "panels.count"},
    {"panels.offset", "panels.count"},
    {"panels.phase", "panels.count"},
    {"panels.bulge", "panels.count"},
    {"panels.slant", "panels.count"},
    {"rods.radius", "rods.count"},
    {"rods.start", "rods.count"},
    {"rods.end", "rods.count"},
    {"rods.offset", "rods.count"},
    {"rods.lean", "rods.count"},
    {"rods.twist", "rods.count"},
    {"rods.follow", "rods.count"},
    {"rods.phase", "rods.count"},
    {"rods.taper", "rods.count"},
    {"rods.ring_thickness", "rods.count"},
    {"base.scale_ratio", "base.depth"},
    {"base.height_ratio", "base.depth"},
    {"base.spike", "base.depth"},
    {"base.spread", "base.depth"},
    {"handles.phase", "handles.count"},
    {"handles.bottom", "handles.count"},
    {"handles.span", "handles.count"},
    {"handles.reach", "handles.count"},
    {"handles.thickness", "handles.count"},
    {"handles.width", "handles.count"},
    {"handles.droop", "handles.count"},
    {"handles.bail_height", "handles.bail_thickness"},
    {"handles.bail_angle", "handles.bail_thickness"},
    {"lid.height", "lid.size"},
    {"lid.dome", "lid.size"},
    {"lid.knob", "lid.size"},
    {"lid.lift", "lid.size"},
};

constexpr size_t find_entry(std::string_view name) {
  for (size_t i = 0; i < kParamCount; ++i)
    if (kEntries[i].name == name) return i;
  return kParamCount;
}
consteval size_t at(std::string_view name) {
  if (find_entry(name) == kParamCount) throw "unknown container parameter";
  return find_entry(name);
}
constexpr bool priors_name_parameters() {
  for (const PriorEntry& q : kPriors)
    if (find_entry(q.name) == kParamCount) return false;
  for (const auto& [name, needs] : kNeeds)
    if (find_entry(name) == kParamCount || find_entry(needs) == kParamCount) return false;
  return true;
}
static_assert(priors_name_parameters(), "every prior entry names a Containers parameter");

// Fixed tessellation: none of these depends on a parameter value.
constexpr int kBodySides = 48, kOuterRings = 14, kInnerRings = 6, kLipRings = 3;
constexpr int kLidSides = 24;
constexpr int kPanelSlots = 8, kPanelRows = 2, kPanelColumns = 4, kPanelLevels = 3;
constexpr int kRodSlots = 12, kRodRings = 5, kRodSides = 6, kHoopSegments = 32, kHoopSides = 5;
constexpr int kHandleSlots = 3, kHandleRings = 10, kHandleSides = 6, kBailRings = 14, kBailSides = 8;
constexpr int kBaseLevels = 3;

float clamp01(float x) {
  return std::clamp(x, 0.0f, 1.0f);
}
float lerp(float a, float b, float t) {
  return a + (b - a) * t;
}
float smoothstep(float e0, float e1, float x) {
  const float t = clamp01((x - e0) / (e1 - e0));
  return t * t * (3.0f - 2.0f * t);
}
Vector3f unit_or(const Vector3f& v, const Vector3f& fallback) {
  const float n = v.norm();
  return n > 1e-12f ? Vector3f(v / n) : fallback;
}

// Element i of a continuous count n: fully present below n - 1, growing in over (n - 1, n), absent above.
float presence(float n, int i) {
  return clamp01(n - static_cast<float>(i));
}
// 2 pi x / m for a continuous m >= 1, linear in m between integers: exact at every integer, and its slope
// in m is at most 2 pi x / (k (k + 1)) instead of 2 pi x / m^2, which keeps small count steps small.
float turn_fraction(float x, float m) {
  const float k = std::floor(m), f = m - k;
  return 2.0f * kPiF * x * lerp(1.0f / k, 1.0f / (k + 1.0f), f);
}
// Angle of element i (phase in units of the spacing): 2 pi (i + phase) / n at every integer n; a growing
// element already sits at its final angle (m = i + 1), so nothing jumps as n crosses an integer (Talton
// 2008 §6.1: continuous counts). |d angle / dn| <= pi.
float slot_angle(float n, int i, float phase) {
  return turn_fraction(static_cast<float>(i) + phase, std::max(n, static_cast<float>(i + 1)));
}
// Angle between neighbouring elements, 2 pi / n at integers.
float spacing(float n) {
  return turn_fraction(1.0f, std::max(n, 1.0f));
}
// Blend of cos(k x) and cos((k + 1) x) for a continuous count k >= 0: periodic in x for every k.
float blended_cos(float count, float x) {
  const float k = std::floor(count), f = count - k;
  return (1.0f - f) * std::cos(k * x) + f * std::cos((k + 1.0f) * x);
}

class Values {
 public:
  explicit Values(const Params& raw) : raw_(raw) {}
  float operator[](size_t i) const { return static_cast<float>(raw_[i]); }

 private:
  const Params& raw_;
};

// The generalized cylinder: outer wall r(theta, t), t in [0, 1] along the height, sections blending a circle,
// polygons and flutes, twisted along the height; points at (r cos theta, y, aspect r sin theta).
class Body {
 public:
  Body(const Values& v, float y0)
      : y0_(y0),
        height_(v[at("body.height")]),
        smooth_(v[at("body.smoothness")]),
        sides_(v[at("body.sides")]),
        polygonality_(v[at("body.polygonality")]),
        aspect_(v[at("body.aspect")]),
        rotation_(v[at("body.rotation")]),
        twist_(v[at("body.twist")]),
        rib_count_(v[at("body.rib_count")]),
        rib_depth_(v[at("body.rib_depth")]),
        round_(v[at("body.bottom_round")]),
        wave_amplitude_(v[at("rim.wave_amplitude")]),
        wave_count_(v[at("rim.wave_count")]),
        spout_(v[at("rim.spout")]) {
    const float m = v[at("body.belly_height")];
    knots_ = {0.0f, 0.5f * m, m, 0.5f * (1.0f + m), 1.0f};
    radii_ = {v[at("body.radius_bottom")], v[at("body.radius_lower")], v[at("body.radius_middle")],
              v[at("body.radius_upper")], v[at("body.radius_top")]};
    for (int k = 0; k < 5; ++k) {  // finite-difference tangents of a cubic Hermite spline
      const int a = std::max(k - 1, 0), b = std::min(k + 1, 4);
      slopes_[k] = (radii_[b] - radii_[a]) / (knots_[b] - knots_[a]);
    }
  }

  float y0() const { return y0_; }
  float height() const { return height_; }
  float wave_amplitude() const { return wave_amplitude_; }

  // Profile radius at height fraction t (clamped to [0, 1]), with the rounded bottom edge.
  float profile(float t) const {
    t = clamp01(t);
    int k = 0;
    while (k < 3 && t > knots_[k + 1]) ++k;
    const float h = knots_[k + 1] - knots_[k], s = (t - knots_[k]) / h;
    const float s2 = s * s, s3 = s2 * s;
    const float cubic = (2 * s3 - 3 * s2 + 1) * radii_[k] + (s3 - 2 * s2 + s) * h * slopes_[k] +
                        (-2 * s3 + 3 * s2) * radii_[k + 1] + (s3 - s2) * h * slopes_[k + 1];
    const float linear = lerp(radii_[k], radii_[k + 1], s);
    const float u = std::min(t / 0.25f, 1.0f);
    const float fillet = std::sqrt(std::max(0.0f, 1.0f - (1.0f - u) * (1.0f - u)));  // quarter circle
    return std::max(lerp(linear, cubic, smooth_), 0.01f) * (1.0f - 0.5f * round_ * (1.0f - fillet));
  }

  // Outer wall radius at angle theta (radians) and height fraction t.
  float radius(float theta, float t) const {
    const float tc = clamp01(t);
    const float phi = theta - rotation_ - twist_ * tc;
    const float n0 = std::floor(sides_), f = sides_ - n0, n1 = std::min(n0 + 1.0f, 8.0f);
    const float polygon = (1.0f - f) * polygon_radius(phi, n0) + f * polygon_radius(phi, n1);
    const float flutes = 1.0f + rib_depth_ * blended_cos(rib_count_, phi);
    return profile(tc) * lerp(1.0f, polygon, polygonality_) * flutes * (1.0f + spout(theta, tc));
  }

  // Height of the wall at angle theta and height fraction t (t may exceed 1 above the rim).
  float y(float theta, float t) const {
    return y0_ + t * height_ + wave_amplitude_ * blended_cos(wave_count_, theta) * smoothstep(0.6f, 1.0f, t) +
           0.25f * height_ * spout(theta, t);
  }

  Vector3f point(float theta, float r, float y) const {
    return {r * std::cos(theta), y, aspect_ * r * std::sin(theta)};
  }
  Vector3f surface(float theta, float t) const { return point(theta, radius(theta, t), y(theta, t)); }
  // Horizontal unit direction from the axis through the wall at theta.
  Vector3f outward(float theta) const {
    return Vector3f(std::cos(theta), 0.0f, aspect_ * std::sin(theta)).normalized();
  }
  // Horizontal unit tangent of the wall at theta, perpendicular to outward(theta).
  Vector3f across(float theta) const {
    return Vector3f(-aspect_ * std::sin(theta), 0.0f, std::cos(theta)).normalized();
  }

 private:
  // Relative outward pull of the spout, a bump around theta = pi near the top.
  float spout(float theta, float t) const {
    const float d = std::remainder(theta - kPiF, 2.0f * kPiF);
    return spout_ * std::exp(-d * d / (2.0f * 0.35f * 0.35f)) * smoothstep(0.75f, 1.0f, t);
  }

  // Regular n-gon with unit circumradius and a vertex at phi = 0.
  static float polygon_radius(float phi, float n) {
    const float sector = 2.0f * kPiF / n;
    const float local = phi - sector * std::floor(phi / sector);
    return std::cos(kPiF / n) / std::cos(local - kPiF / n);
  }

  float y0_, height_, smooth_, sides_, polygonality_, aspect_, rotation_, twist_, rib_count_, rib_depth_,
      round_;
  float wave_amplitude_, wave_count_, spout_;
  std::array<float, 5> knots_{}, radii_{}, slopes_{};
};

// Rim geometry shared by the body, lid and bail.
struct Rim {
  float height, thickness, flare, wall;
  float top(const Body& body) const { return body.y0() + body.height() + body.wave_amplitude() + height; }
};

void add_body(const Body& body, const Rim& rim, float floor_thickness, Mesh& out) {
  std::vector<Vector3f> grid;
  grid.reserve(kBodySides * (kOuterRings + kLipRings + kInnerRings));
  std::array<float, kBodySides> angles{};
  for (int j = 0; j < kBodySides; ++j) angles[j] = 2.0f * kPiF * static_cast<float>(j) / kBodySides;
  for (int k = 0; k < kOuterRings; ++k) {  // denser near the bottom edge and the rim
    const float t = 0.5f - 0.5f * std::cos(kPiF * static_cast<float>(k) / (kOuterRings - 1));
    for (float a : angles) grid.push_back(body.surface(a, t));
  }
  for (int k = 0; k < kLipRings; ++k) {
    for (float a : angles) {
      const float r = body.radius(a, 1.0f), y = body.y(a, 1.0f);
      if (k == 0) grid.push_back(body.point(a, r + rim.thickness, y + 0.4f * rim.height));
      if (k == 1) grid.push_back(body.point(a, r + rim.thickness + rim.flare, y + rim.height));
      if (k == 2)
        grid.push_back(body.point(a, std::max(r + 0.7f * rim.flare - rim.wall, 0.3f * r), y + rim.height));
    }
  }
  const float t_floor = floor_thickness / body.height();
  for (int k = 0; k < kInnerRings; ++k) {
    const float t = lerp(1.0f, t_floor, static_cast<float>(k) / (kInnerRings - 1));
    for (float a : angles) {
      const float r = body.radius(a, t);
      grid.push_back(body.point(a, std::max(r - rim.wall, 0.3f * r), body.y(a, t)));
    }
  }
  add_swept_solid(grid, kBodySides, Vector3f(0, body.y0(), 0), Vector3f(0, body.y0() + floor_thickness, 0),
                  Part::kBody, out);
}

// Returns the lid's top height (the rim top when there is no lid).
float add_lid(const Body& body, const Rim& rim, const Values& v, Mesh& out) {
  const float size = v[at("lid.size")] * smoothstep(0.5f, 0.8f, v[at("lid.size")]), dome = v[at("lid.dome")];
  const float h = size * v[at("lid.height")], knob = size * v[at("lid.knob")];
  const float y_base = rim.top(body) + v[at("lid.lift")];
  // (radius factor, height fraction of h) per ring; the knob rings follow.
  constexpr std::array<float, 3> kDome = {0.4f, 0.75f, 0.93f};
  std::vector<Vector3f> grid;
  grid.reserve(kLidSides * 7);
  auto ring = [&](float factor, float radius_add, float y) {
    for (int j = 0; j < kLidSides; ++j) {
      const float a = 2.0f * kPiF * static_cast<float>(j) / kLidSides;
      const float r = size * (body.radius(a, 1.0f) + rim.thickness + rim.flare);
      grid.push_back(body.point(a, factor * r + radius_add, y));
    }
  };
  ring(1.0f, 0.0f, y_base);
  ring(1.0f, 0.0f, y_base + 0.15f * h);
  for (float q : kDome) {
    const float factor = lerp(1.0f - q, std::sqrt(1.0f - q * q), dome);
    ring(factor, 0.0f, y_base + (0.15f + 0.85f * q) * h);
  }
  ring(0.0f, 0.4f * knob, y_base + h);
  ring(0.0f, knob, y_base + h + knob);
  const float top = y_base + h + 1.8f * knob;
  add_swept_solid(grid, kLidSides, Vector3f(0, y_base, 0), Vector3f(0, top, 0), Part::kBody, out);
  return std::max(top, rim.top(body));
}

// Trapezoid slabs lying on the wall, rows x slots, each swept across its width (extrude of a wall patch).
void add_panels(const Body& body, const Values& v, Mesh& out) {
  const float count = v[at("panels.count")], rows = v[at("panels.rows")];
  const float width = v[at("panels.width")], height = v[at("panels.height")], center = v[at("panels.center")];
  const float row_spacing = v[at("panels.row_spacing")], taper = v[at("panels.taper")];
  const float depth = v[at("panels.depth")], offset = v[at("panels.offset")], phase = v[at("panels.phase")];
  const float bulge = v[at("panels.bulge")], slant = v[at("panels.slant")];
  std::vector<Vector3f> grid;
  for (int row = 0; row < kPanelRows; ++row) {
    const float row_presence = presence(rows, row);
    const float t_center = center + (static_cast<float>(row) - 0.5f) * (rows - 1.0f) * row_spacing;
    for (int i = 0; i < kPanelSlots; ++i) {
      const float s = presence(count, i) * row_presence;
      const float theta_c = slot_angle(count, i, phase);
      const float half_width = 0.5f * width * spacing(count) * s, half_height = 0.5f * height * s;
      grid.clear();
      for (int c = 0; c < kPanelColumns; ++c) {
        const float a = -1.0f + 2.0f * static_cast<float>(c) / (kPanelColumns - 1);
        std::array<Vector3f, kPanelLevels> inner, outer;
        for (int l = 0; l < kPanelLevels; ++l) {
          const float b = static_cast<float>(l) / (kPanelLevels - 1);
          const float theta = theta_c + a * half_width * lerp(1.0f, taper, b) + slant * b * 2.0f * half_width;
          const float t = clamp01(t_center + (2.0f * b - 1.0f) * half_height);
          const Vector3f p = body.surface(theta, t), n = body.outward(theta);
          const float swell = bulge * s * (1.0f - a * a) * std::sin(kPiF * b);
          inner[l] = p + n * (offset - 0.5f * depth * s);
          outer[l] = p + n * (offset + depth * s + swell);
        }
        // Section across the slab: up the inner face, down the outer face (clockwise seen along +theta).
        for (int l = 0; l < kPanelLevels; ++l) grid.push_back(inner[l]);
        for (int l = kPanelLevels - 1; l >= 0; --l) grid.push_back(outer[l]);
      }
      const int n = 2 * kPanelLevels;
      Vector3f first = Vector3f::Zero(), last = Vector3f::Zero();
      for (int k = 0; k < n; ++k) {
        first += grid[k] / n;
        last += grid[grid.size() - n + k] / n;
      }
      add_swept_solid(grid, n, first, last, Part::kPanel, out);
    }
  }
}

void add_rods(const Body& body, const Values& v, Mesh& out) {
  const float count = v[at("rods.count")], radius = v[at("rods.radius")];
  const float start = v[at("rods.start")], end = v[at("rods.end")], offset = v[at("rods.offset")];
  const float lean = v[at("rods.lean")], twist = v[at("rods.twist")], follow = v[at("rods.follow")];
  const float phase = v[at("rods.phase")], taper = v[at("rods.taper")], hoop = v[at("rods.ring_thickness")];
  // Centre line of a rod (or hoop) at angle theta and height fraction t, sigma in [0, 1] from bottom to top.
  auto center_line = [&](float theta, float t, float sigma) {
    return Vector3f(body.surface(theta, t) + body.outward(theta) * (offset + radius + lean * sigma));
  };
  std::vector<Vector3f> grid;
  for (int i = 0; i < kRodSlots; ++i) {
    const float s = presence(count, i);
    const float phi = slot_angle(count, i, phase);
    const Vector3f bottom = center_line(phi, start, 0.0f), top = center_line(phi + twist, end, 1.0f);
    std::array<Vector3f, kRodRings> path;
    for (int k = 0; k < kRodRings; ++k) {
      const float sigma = static_cast<float>(k) / (kRodRings - 1);
      const Vector3f curved = center_line(phi + twist * sigma, lerp(start, end, sigma), sigma);
      path[k] = bottom + (top - bottom) * sigma + (curved - bottom - (top - bottom) * sigma) * follow;
    }
    const Vector3f mid = path[kRodRings / 2];
    grid.clear();
    for (int k = 0; k < kRodRings; ++k) {
      const Vector3f tangent = path[std::min(k + 1, kRodRings - 1)] - path[std::max(k - 1, 0)];
      const auto [e1, e2] = perpendicular_frame(tangent);
      const float r = s * radius * lerp(1.0f, taper, static_cast<float>(k) / (kRodRings - 1));
      append_section(mid + s * (path[k] - mid), e2, e1, r, r, kRodSides, grid);
    }
    add_swept_solid(grid, kRodSides, std::nullopt, std::nullopt, Part::kRod, out);
  }
  for (int h = 0; h < 2; ++h) {  // hoops through the rod bottoms and tops
    const float t = h == 0 ? start : end, sigma = static_cast<float>(h);
    std::array<Vector3f, kHoopSegments> path;
    for (int m = 0; m < kHoopSegments; ++m)
      path[m] = center_line(2.0f * kPiF * static_cast<float>(m) / kHoopSegments, t, sigma);
    grid.clear();
    for (int m = 0; m < kHoopSegments; ++m) {
      const Vector3f tangent = path[(m + 1) % kHoopSegments] - path[(m + kHoopSegments - 1) % kHoopSegments];
      const auto [e1, e2] = perpendicular_frame(tangent);
      append_section(path[m], e2, e1, hoop, hoop, kHoopSides, grid);
    }
    add_swept_loop(grid, kHoopSides, Part::kRod, out);
  }
}

// Cubic Bezier point and derivative.
std::pair<Vector3f, Vector3f> bezier(const std::array<Vector3f, 4>& p, float u) {
  const float w = 1.0f - u;
  const Vector3f point = w * w * w * p[0] + 3 * w * w * u * p[1] + 3 * w * u * u * p[2] + u * u * u * p[3];
  const Vector3f derivative = 3 * (w * w * (p[1] - p[0]) + 2 * w * u * (p[2] - p[1]) + u * u * (p[3] - p[2]));
  return {point, derivative};
}

// Tube of elliptic section along a Bezier curve lying in the plane perpendicular to `normal`.
void add_curved_tube(const std::array<Vector3f, 4>& control, const Vector3f& normal, float r_in_plane,
                     float r_across, int rings, int sides, Part part, Mesh& out) {
  std::vector<Vector3f> grid;
  grid.reserve(rings * sides);
  for (int k = 0; k < rings; ++k) {
    const auto [p, d] = bezier(control, static_cast<float>(k) / (rings - 1));
    const Vector3f u = unit_or(d.cross(normal), Vector3f::UnitY());  // u x normal = -d: the expected winding
    append_section(p, u, normal, r_in_plane, r_across, sides, grid);
  }
  add_swept_solid(grid, sides, std::nullopt, std::nullopt, part, out);
}

void add_handles(const Body& body, const Values& v, Mesh& out) {
  const float count = v[at("handles.count")], phase = v[at("handles.phase")];
  const float bottom = v[at("handles.bottom")], top = std::min(bottom + v[at("handles.span")], 1.0f);
  const float reach = v[at("handles.reach")], thickness = v[at("handles.thickness")];
  const float width = v[at("handles.width")], droop = v[at("handles.droop")];
  for (int i = 0; i < kHandleSlots; ++i) {
    const float s = presence(count, i);
    const float phi = slot_angle(count, i, phase);
    const Vector3f n = body.outward(phi);
    const Vector3f p0 = body.surface(phi, bottom), p3 = body.surface(phi, top);
    const Vector3f bend = n * (s * reach / 0.75f) + Vector3f::UnitY() * (droop * (p3.y() - p0.y()));
    add_curved_tube({p0, p0 + bend, p3 + bend, p3}, body.across(phi), s * thickness, s * thickness * width,
                    kHandleRings, kHandleSides, Part::kHandle, out);
  }
}

// A bail arching over the top between two points of the rim, opposite each other.
void add_bail(const Body& body, const Rim& rim, float top, const Values& v, Mesh& out) {
  const float presence = smoothstep(0.01f, 0.014f, v[at("handles.bail_thickness")]);
  const float thickness = presence * v[at("handles.bail_thickness")], psi = v[at("handles.bail_angle")];
  const float t = 0.9f, stand_off = thickness + rim.thickness;
  const Vector3f a = body.surface(psi, t) + body.outward(psi) * stand_off;
  const Vector3f b = body.surface(psi + kPiF, t) + body.outward(psi + kPiF) * stand_off;
  // A Bezier with both inner controls raised by d peaks at 0.75 d; a thin bail shrinks onto the rim chord.
  const float rise = presence * (top + v[at("handles.bail_height")] - 0.5f * (a.y() + b.y())) / 0.75f;
  const Vector3f up = Vector3f::UnitY() * rise;
  const Vector3f normal = unit_or(Vector3f::UnitY().cross(b - a), Vector3f::UnitZ());
  add_curved_tube({a, a + up, b + up, b}, normal, thickness, thickness, kBailRings, kBailSides, Part::kHandle,
                  out);
}

// Fractal base: a plate whose lower face is subdivided 2 x 2, each cell scaled and extruded down (with the
// extrude operator's face scaling), recursively; leaves end in pyramids (mesh-growing extrude / subdivide /
// pyramid). Level l grows in with weight clamp(depth - l + 1, 0, 1).
class Base {
 public:
  explicit Base(const Values& v)
      : width_(v[at("base.width")]),
        ratio_(v[at("base.scale_ratio")]),
        taper_(v[at("base.taper")]),
        spread_(v[at("base.spread")]),
        rotation_(v[at("base.rotation")]) {
    const float depth = v[at("base.depth")], spike = v[at("base.spike")];
    float h = v[at("base.height")];
    float below = 0.0f;  // depth of level l's lower face under the plate's
    for (int l = 0; l <= kBaseLevels; ++l) {
      weight_[l] = l == 0 ? 1.0f : clamp01(depth - static_cast<float>(l) + 1.0f);
      height_[l] = h * weight_[l];
      h *= v[at("base.height_ratio")];
    }
    for (int l = 0; l <= kBaseLevels; ++l) {
      const float next = l < kBaseLevels ? weight_[l + 1] : 0.0f;
      spike_[l] = l == 0 ? 0.0f : spike * height_[l] * (1.0f - next);
      if (l > 0) below += height_[l];
      reach_ = std::max(reach_, below + spike_[l]);
    }
    top_ = reach_ + height_[0];
  }

  // Height of the plate's top, where the body stands.
  float top() const { return top_; }

  void add(Mesh& out) const {
    std::array<Vector3f, 4> corners;
    for (int j = 0; j < 4; ++j) {
      const float a = rotation_ + kPiF / 4 + kPiF / 2 * static_cast<float>(j);
      corners[j] =
          Vector3f(std::sqrt(2.0f) * width_ * std::cos(a), top_, std::sqrt(2.0f) * width_ * std::sin(a));
    }
    add_block(0, corners, out);
  }

 private:
  static Vector3f bilinear(const std::array<Vector3f, 4>& q, float u, float v) {
    return (1 - u) * (1 - v) * q[0] + u * (1 - v) * q[1] + u * v * q[2] + (1 - u) * v * q[3];
  }

  // Extrudes the face `top` (corners clockwise seen from above) down by the level's height.
  void add_block(int level, const std::array<Vector3f, 4>& top, Mesh& out) const {
    const Vector3f center = (top[0] + top[1] + top[2] + top[3]) / 4;
    std::array<Vector3f, 4> bottom;
    std::vector<Vector3f> grid(8);
    for (int j = 0; j < 4; ++j) {
      bottom[j] = center + taper_ * (top[j] - center) - Vector3f::UnitY() * height_[level];
      grid[j] = bottom[j];
      grid[4 + j] = top[j];
    }
    const Vector3f apex = center - Vector3f::UnitY() * (height_[level] + spike_[level]);
    add_swept_solid(grid, 4, apex, std::nullopt, Part::kBase, out);
    if (level == kBaseLevels) return;
    const float q = 0.25f + 0.2f * spread_, half = 0.25f * ratio_;
    for (int cell = 0; cell < 4; ++cell) {
      const float u = 0.5f + ((cell & 1) ? q : -q), v = 0.5f + ((cell & 2) ? q : -q);
      add_block(level + 1,
                {bilinear(bottom, u - half, v - half), bilinear(bottom, u + half, v - half),
                 bilinear(bottom, u + half, v + half), bilinear(bottom, u - half, v + half)},
                out);
    }
  }

  float width_, ratio_, taper_, spread_, rotation_;
  std::array<float, kBaseLevels + 1> weight_{}, height_{}, spike_{};
  float reach_ = 0.0f, top_ = 0.0f;
};

class ContainersModel : public ProceduralModel {
 public:
  ContainersModel() : spec_(make_spec()), presets_(make_presets()) {
    for (const Preset& p : presets_) spec_.from_map(p.values);  // a bad preset fails at registration
  }
  std::string name() const override { return "containers"; }
  std::string description() const override {
    return "vessels: generalized-cylinder body, trapezoid panels, vertical rods, fractal base, handles, lid "
           "(Yumer et al. 2015)";
  }
  const ParamSpec& spec() const override { return spec_; }
  const std::vector<Preset>& presets() const override { return presets_; }
  const DesignPrior& design_prior() const override {
    // Mostly near the presets, few redraws: a looser mixture (0.65, redraw 0.15) reached the presets half as
    // well from the same sampler (docs/RESULTS.md, "Choosing the prior and the rule").
    static const DesignPrior prior{.preset_weight = 0.85, .blend = 0.5, .redraw = 0.05, .jitter = 0.03};
    return prior;
  }

  Mesh generate(const Params& raw) const override {
    spec_.validate(raw);
    const Values v(raw);
    const Base base(v);
    const Body body(v, base.top());
    const Rim rim{v[at("rim.height")], v[at("rim.thickness")], v[at("rim.flare")],
                  v[at("body.wall_thickness")]};
    Mesh out;
    out.positions.reserve(5000);
    out.triangles.reserve(7000);
    out.parts.reserve(7000);
    add_body(body, rim, v[at("body.floor_thickness")], out);
    const float top = add_lid(body, rim, v, out);
    add_panels(body, v, out);
    add_rods(body, v, out);
    base.add(out);
    add_handles(body, v, out);
    add_bail(body, rim, top, v, out);
    // Stand on y = 0 (a drooping handle may reach below the base).
    float lowest = 0.0f;
    for (const Vector3f& p : out.positions) lowest = std::min(lowest, p.y());
    for (Vector3f& p : out.positions) p.y() -= lowest;
    out.compute_normals();
    return out;
  }

 private:
  static ParamSpec make_spec() {
    std::vector<Param> params;
    for (const Entry& e : kEntries)
      params.push_back({std::string(e.name), e.min, e.max, e.value, std::string(e.description)});
    apply_priors(params, kPriors);
    for (const auto& [name, needs] : kNeeds) params[find_entry(name)].prior.needs = needs;
    return ParamSpec(std::move(params));
  }

  static std::vector<Preset> make_presets() {
    return {
        {"default", "a round jar with two handles on a four-footed base", {}},
        {"vase",
         "tall vase with a narrow neck and a flared lip",
         {{"body.height", 0.85},
          {"body.radius_bottom", 0.12},
          {"body.radius_lower", 0.21},
          {"body.radius_middle", 0.24},
          {"body.radius_upper", 0.11},
          {"body.radius_top", 0.1},
          {"body.belly_height", 0.38},
          {"body.bottom_round", 0.4},
          {"body.wall_thickness", 0.008},
          {"rim.height", 0.012},
          {"rim.flare", 0.07},
          {"rim.thickness", 0.004},
          {"handles.count", 0.0},
          {"base.depth", 0.0},
          {"base.width", 0.09},
          {"base.height", 0.025}}},
        {"basket",
         "woven basket: rounded square, flutes, rods with hoops and a bail handle",
         {{"body.height", 0.42},          {"body.radius_bottom", 0.26}, {"body.radius_lower", 0.3},
          {"body.radius_middle", 0.33},   {"body.radius_upper", 0.36},  {"body.radius_top", 0.38},
          {"body.belly_height", 0.5},     {"body.sides", 4.0},          {"body.polygonality", 0.35},
          {"body.aspect", 0.75},          {"body.rotation", kPi / 4},   {"body.rib_count", 24.0},
          {"body.rib_depth", 0.03},       {"body.bottom_round", 0.2},   {"rim.height", 0.025},
          {"rim.thickness", 0.015},       {"rim.flare", 0.0},           {"rods.count", 12.0},
          {"rods.radius", 0.009},         {"rods.offset", 0.0},         {"rods.end", 1.0},
          {"rods.ring_thickness", 0.012}, {"handles.count", 0.0},       {"handles.bail_thickness", 0.014},
          {"handles.bail_height", 0.35},  {"base.depth", 0.0},          {"base.width", 0.2},
          {"base.height", 0.012}}},
        {"bowl",
         "wide shallow bowl on four small feet",
         {{"body.height", 0.28},
          {"body.radius_bottom", 0.16},
          {"body.radius_lower", 0.33},
          {"body.radius_middle", 0.42},
          {"body.radius_upper", 0.47},
          {"body.radius_top", 0.5},
          {"body.belly_height", 0.5},
          {"body.bottom_round", 0.6},
          {"body.wall_thickness", 0.014},
          {"rim.height", 0.008},
          {"rim.flare", 0.015},
          {"handles.count", 0.0},
          {"base.depth", 1.0},
          {"base.width", 0.12},
          {"base.height", 0.012},
          {"base.scale_ratio", 0.55},
          {"base.height_ratio", 1.5},
          {"base.spike", 0.0},
          {"base.spread", 0.6}}},
        {"lantern",
         "square lantern: glass panels, corner posts with hoops, pyramid roof, ring handle, footed base",
         {{"body.height", 0.55},
          {"body.radius_bottom", 0.2},
          {"body.radius_lower", 0.21},
          {"body.radius_middle", 0.21},
          {"body.radius_upper", 0.21},
          {"body.radius_top", 0.2},
          {"body.smoothness", 0.0},
          {"body.sides", 4.0},
          {"body.polygonality", 1.0},
          {"body.rotation", kPi / 4},
          {"body.bottom_round", 0.0},
          {"rim.height", 0.01},
          {"rim.thickness", 0.01},
          {"rim.flare", 0.0},
          {"panels.count", 4.0},
          {"panels.width", 0.8},
          {"panels.height", 0.75},
          {"panels.center", 0.5},
          {"panels.depth", 0.006},
          {"panels.offset", 0.004},
          {"rods.count", 4.0},
          {"rods.phase", 0.5},
          {"rods.radius", 0.016},
          {"rods.end", 1.05},
          {"rods.offset", 0.0},
          {"rods.follow", 0.0},
          {"rods.ring_thickness", 0.012},
          {"handles.count", 0.0},
          {"handles.bail_thickness", 0.014},
          {"handles.bail_height", 0.12},
          {"lid.size", 1.05},
          {"lid.height", 0.22},
          {"lid.dome", 0.0},
          {"lid.knob", 0.035},
          {"base.depth", 1.0},
          {"base.width", 0.24},
          {"base.height", 0.03},
          {"base.scale_ratio", 0.35},
          {"base.height_ratio", 1.2},
          {"base.spread", 0.8},
          {"base.spike", 0.0}}},
        {"bottle",
         "bottle with a shoulder, a long neck and a beaded lip",
         {{"body.height", 0.95},
          {"body.radius_bottom", 0.17},
          {"body.radius_lower", 0.18},
          {"body.radius_middle", 0.18},
          {"body.radius_upper", 0.06},
          {"body.radius_top", 0.055},
          {"body.belly_height", 0.55},
          {"body.bottom_round", 0.3},
          {"body.wall_thickness", 0.008},
          {"rim.height", 0.03},
          {"rim.thickness", 0.01},
          {"rim.flare", 0.0},
          {"handles.count", 0.0},
          {"base.depth", 0.0},
          {"base.width", 0.1},
          {"base.height", 0.01}}},
        {"amphora",
         "amphora: slim belly, narrow neck, two tall handles, pointed fractal foot",
         {{"body.height", 0.8},         {"body.radius_bottom", 0.06}, {"body.radius_lower", 0.2},
          {"body.radius_middle", 0.25}, {"body.radius_upper", 0.1},   {"body.radius_top", 0.09},
          {"body.belly_height", 0.45},  {"rim.flare", 0.04},          {"handles.count", 2.0},
          {"handles.bottom", 0.6},      {"handles.span", 0.38},       {"handles.reach", 0.12},
          {"handles.thickness", 0.012}, {"handles.width", 1.8},       {"base.depth", 2.0},
          {"base.width", 0.09},         {"base.height", 0.03},        {"base.taper", 0.85},
          {"base.scale_ratio", 0.85},   {"base.height_ratio", 0.7},   {"base.spike", 0.4}}},
        {"pitcher",
         "pitcher with a spout and one strap handle",
         {{"body.height", 0.7},
          {"body.radius_bottom", 0.2},
          {"body.radius_lower", 0.23},
          {"body.radius_middle", 0.22},
          {"body.radius_upper", 0.17},
          {"body.radius_top", 0.18},
          {"rim.spout", 0.28},
          {"rim.flare", 0.03},
          {"handles.count", 1.0},
          {"handles.bottom", 0.25},
          {"handles.span", 0.6},
          {"handles.reach", 0.14},
          {"handles.thickness", 0.012},
          {"handles.width", 2.2},
          {"base.depth", 0.0},
          {"base.width", 0.12}}},
        {"planter",
         "hexagonal planter with trapezoid panels on a three-level fractal base",
         {{"body.height", 0.5},         {"body.radius_bottom", 0.22}, {"body.radius_lower", 0.24},
          {"body.radius_middle", 0.26}, {"body.radius_upper", 0.28},  {"body.radius_top", 0.3},
          {"body.smoothness", 0.0},     {"body.sides", 6.0},          {"body.polygonality", 1.0},
          {"body.bottom_round", 0.0},   {"panels.count", 6.0},        {"panels.phase", 0.5},
          {"panels.width", 0.7},        {"panels.taper", 1.3},        {"panels.height", 0.6},
          {"panels.depth", 0.01},       {"handles.count", 0.0},       {"base.depth", 3.0},
          {"base.width", 0.3},          {"base.height", 0.04},        {"base.scale_ratio", 0.8},
          {"base.height_ratio", 0.9},   {"base.spike", 0.8}}},
        {"jug",
         "round-bellied jug with a narrow neck and one handle from shoulder to neck",
         {{"body.height", 0.75},
          {"body.radius_bottom", 0.17},
          {"body.radius_lower", 0.26},
          {"body.radius_middle", 0.28},
          {"body.radius_upper", 0.15},
          {"body.radius_top", 0.08},
          {"body.belly_height", 0.4},
          {"body.bottom_round", 0.5},
          {"rim.height", 0.025},
          {"rim.thickness", 0.008},
          {"rim.flare", 0.02},
          {"handles.count", 1.0},
          {"handles.bottom", 0.45},
          {"handles.span", 0.45},
          {"handles.reach", 0.12},
          {"handles.thickness", 0.014},
          {"base.depth", 0.0},
          {"base.width", 0.12},
          {"base.height", 0.01}}},
        {"urn",
         "lidded urn with two high handles on a stepped pedestal",
         {{"body.height", 0.7},        {"body.radius_bottom", 0.1},
          {"body.radius_lower", 0.22}, {"body.radius_middle", 0.27},
          {"body.radius_upper", 0.21}, {"body.radius_top", 0.17},
          {"body.belly_height", 0.5},  {"body.bottom_round", 0.5},
          {"rim.height", 0.02},        {"rim.thickness", 0.012},
          {"rim.flare", 0.01},         {"handles.count", 2.0},
          {"handles.bottom", 0.62},    {"handles.span", 0.3},
          {"handles.reach", 0.08},     {"handles.thickness", 0.012},
          {"lid.size", 1.0},           {"lid.height", 0.14},
          {"lid.dome", 1.0},           {"lid.knob", 0.03},
          {"base.depth", 1.0},         {"base.width", 0.13},
          {"base.height", 0.04},       {"base.scale_ratio", 0.95},
          {"base.height_ratio", 0.6},  {"base.taper", 0.8},
          {"base.spike", 0.0},         {"base.spread", 0.0}}},
        {"goblet",
         "goblet: a wide cup on a slender stem and a flat foot",
         {{"body.height", 0.8},
          {"body.radius_bottom", 0.035},
          {"body.radius_lower", 0.03},
          {"body.radius_middle", 0.06},
          {"body.radius_upper", 0.22},
          {"body.radius_top", 0.26},
          {"body.belly_height", 0.45},
          {"body.bottom_round", 0.0},
          {"body.floor_thickness", 0.06},
          {"body.wall_thickness", 0.006},
          {"rim.height", 0.005},
          {"rim.thickness", 0.0},
          {"rim.flare", 0.01},
          {"handles.count", 0.0},
          {"base.depth", 0.0},
          {"base.width", 0.14},
          {"base.height", 0.012},
          {"base.rotation", 0.0}}},
        {"mug",
         "straight mug with one loop handle",
         {{"body.height", 0.45},
          {"body.radius_bottom", 0.19},
          {"body.radius_lower", 0.19},
          {"body.radius_middle", 0.19},
          {"body.radius_upper", 0.19},
          {"body.radius_top", 0.2},
          {"body.bottom_round", 0.2},
          {"body.wall_thickness", 0.02},
          {"rim.height", 0.008},
          {"rim.thickness", 0.004},
          {"rim.flare", 0.0},
          {"handles.count", 1.0},
          {"handles.bottom", 0.2},
          {"handles.span", 0.6},
          {"handles.reach", 0.16},
          {"handles.thickness", 0.02},
          {"base.depth", 0.0},
          {"base.width", 0.05},
          {"base.height", 0.005}}},
        {"canister",
         "octagonal tea canister with a flat lid and a knob",
         {{"body.height", 0.6},        {"body.radius_bottom", 0.2}, {"body.radius_lower", 0.2},
          {"body.radius_middle", 0.2}, {"body.radius_upper", 0.2},  {"body.radius_top", 0.19},
          {"body.smoothness", 0.0},    {"body.sides", 8.0},         {"body.polygonality", 1.0},
          {"body.bottom_round", 0.1},  {"rim.height", 0.01},        {"rim.thickness", 0.006},
          {"rim.flare", 0.0},          {"handles.count", 0.0},      {"lid.size", 1.05},
          {"lid.height", 0.06},        {"lid.dome", 0.3},           {"lid.knob", 0.03},
          {"base.depth", 0.0},         {"base.width", 0.05},        {"base.height", 0.005}}},
    };
  }

  ParamSpec spec_;
  std::vector<Preset> presets_;
};

}  // namespace

std::unique_ptr<ProceduralModel> make_containers() {
  return std::make_unique<ContainersModel>();
}

}  // namespace procspace
