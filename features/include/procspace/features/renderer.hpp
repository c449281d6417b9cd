// Offscreen rendering of meshes: shaded thumbnails and binary silhouettes, behind an interface so that a
// backend other than OSMesa (EGL surfaceless) can be added when Mesa drops OSMesa.
#pragma once
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "procspace/features/image.hpp"
#include "procspace/models/mesh.hpp"

namespace procspace {

// Where the camera looks from: `direction` points from the object towards the camera (need not be unit),
// `up` is the world direction that appears upwards in the image (must not be parallel to direction).
struct View {
  Eigen::Vector3f direction = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f up = Eigen::Vector3f::UnitY();
  bool orthographic = true;
};

// A 3/4 perspective view from the front-right and a little above (35 deg azimuth, 25 deg elevation), +Y up.
View three_quarter_view();
// Orthographic view from +Z towards the origin, +Y up, +X to the right.
View front_view();

// Not thread safe: each thread uses its own Renderer; one Renderer reuses its context for every call.
// Every call normalizes the mesh to its bounding sphere (centre of the bounding box, radius of the farthest
// vertex from it), so images do not depend on the mesh's position or size. Images are top row first.
// Throws Error for an empty or degenerate mesh, a mesh that fails validate(), a bad view or a size outside
// [1, kMaxRenderSize].
class Renderer {
 public:
  static constexpr int kMaxRenderSize = 2048;

  virtual ~Renderer() = default;
  // RGB image: part colours from material(part), two directional lights + ambient (Lambert with a little
  // specular), both faces lit, depth tested, light-grey background (kShadedBackground), antialiased by 2x
  // supersampling. The bounding sphere fills the shorter side of the frame with a 5% margin.
  virtual Image shaded(const Mesh& mesh, const View& view, int width, int height) = 0;
  // 1-channel mask, 255 where the mesh covers the pixel centre, 0 elsewhere. Always orthographic
  // (view.orthographic is ignored); the bounding sphere's diameter spans the frame exactly.
  virtual Image silhouette(const Mesh& mesh, const View& view, int size) = 0;
  // silhouette() for each view, faster: the mesh is checked and uploaded once for all views.
  virtual std::vector<Image> silhouettes(const Mesh& mesh, const std::vector<View>& views, int size) = 0;
  // Backend, GL renderer and GL version strings, e.g. "OSMesa; llvmpipe (LLVM 15.0.6, 256 bits); 4.5 ...".
  virtual std::string info() = 0;
};

inline constexpr uint8_t kShadedBackground = 240;

// The OSMesa (Mesa llvmpipe) renderer. Every GL entry point is resolved through OSMesaGetProcAddress, so it
// also works in processes that load glvnd's libGL/libOpenGL (Qt). Throws Error if no context can be made.
std::unique_ptr<Renderer> make_offscreen_renderer();

// The "2D render" of a shape (Yumer et al. compute Trees features on 2D renders): shaded() from front_view()
// at size x size, converted to 1-channel Rec. 601 luminance. Parts keep distinct grey levels (bark darker
// than leaves), Lambert shading carries the relief that texton filters respond to, and the background is a
// constant kShadedBackground, so filters see no texture outside the shape. With supersample k > 1 it is
// shaded at k x size (on top of shaded()'s own 2x) and each k x k block averaged: a leaf a few pixels wide
// moved by part of a pixel changes its pixels by about that part; background blocks stay the background.
Image front_render(Renderer& renderer, const Mesh& mesh, int size, int supersample = 1);

}  // namespace procspace
