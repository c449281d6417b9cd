#include "render_camera.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>

#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace {

View three_quarter_view() {
  const float azimuth = 35.0f * static_cast<float>(M_PI) / 180.0f;
  const float elevation = 25.0f * static_cast<float>(M_PI) / 180.0f;
  const Eigen::Vector3f direction(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                                  std::cos(elevation) * std::cos(azimuth));
  return View{direction, Eigen::Vector3f::UnitY(), false};
}

View front_view() {
  return View{Eigen::Vector3f::UnitZ(), Eigen::Vector3f::UnitY(), true};
}

namespace render {

BoundingSphere bounding_sphere(const Mesh& mesh) {
  if (mesh.empty()) throw Error("cannot render an empty mesh (no triangles)");
  mesh.validate();
  const auto [lo, hi] = mesh.bounds();
  BoundingSphere sphere{0.5f * (lo + hi), 0.0f};
  for (const Eigen::Vector3f& p : mesh.positions)
    sphere.radius = std::max(sphere.radius, (p - sphere.center).norm());
  if (!(sphere.radius > 1e-20f))
    throw Error(fmt::format("cannot render a degenerate mesh: its {} vertices are all at one point",
                            mesh.vertex_count()));
  return sphere;
}

Camera fit_camera(const View& view, const BoundingSphere& sphere, int width, int height, float margin) {
  const float length = view.direction.norm();
  if (!view.direction.allFinite() || !(length > 1e-12f))
    throw Error("view direction must be a finite non-zero vector");
  const Eigen::Vector3f z = view.direction / length;
  const Eigen::Vector3f x_raw = view.up.cross(z);
  if (!x_raw.allFinite() || x_raw.norm() < 1e-6f * std::max(view.up.norm(), 1e-30f))
    throw Error(fmt::format("view up ({}, {}, {}) is zero or parallel to the view direction", view.up.x(),
                            view.up.y(), view.up.z()));
  const Eigen::Vector3f x = x_raw.normalized();
  const Eigen::Vector3f y = z.cross(x);

  const float r = sphere.radius;
  const float distance = view.orthographic ? 2.0f * r : 3.0f * r;
  const Eigen::Vector3f eye = sphere.center + distance * z;
  Camera camera;
  camera.model_view.setIdentity();
  camera.model_view.block<1, 3>(0, 0) = x.transpose();
  camera.model_view.block<1, 3>(1, 0) = y.transpose();
  camera.model_view.block<1, 3>(2, 0) = z.transpose();
  camera.model_view.block<3, 1>(0, 3) = Eigen::Vector3f(-x.dot(eye), -y.dot(eye), -z.dot(eye));

  // Depth range holds the sphere with 1% slack, so vertices on it are never clipped.
  const float near = distance - 1.01f * r, far = distance + 1.01f * r;
  // Half extents of the frame at the sphere's centre (ortho) or on the near plane (perspective).
  const float half = view.orthographic ? r : near * std::tan(std::asin(r / distance));
  const float aspect = static_cast<float>(width) / static_cast<float>(height);
  const float top = margin * half * (aspect < 1.0f ? 1.0f / aspect : 1.0f);
  const float right = top * aspect;
  Eigen::Matrix4f& p = camera.projection;
  p.setZero();
  if (view.orthographic) {  // glOrtho(-right, right, -top, top, near, far)
    p(0, 0) = 1.0f / right;
    p(1, 1) = 1.0f / top;
    p(2, 2) = -2.0f / (far - near);
    p(2, 3) = -(far + near) / (far - near);
    p(3, 3) = 1.0f;
  } else {  // glFrustum(-right, right, -top, top, near, far)
    p(0, 0) = near / right;
    p(1, 1) = near / top;
    p(2, 2) = -(far + near) / (far - near);
    p(2, 3) = -2.0f * far * near / (far - near);
    p(3, 2) = -1.0f;
  }
  return camera;
}

void check_size(int width, int height, const char* what) {
  if (width < 1 || height < 1 || width > Renderer::kMaxRenderSize || height > Renderer::kMaxRenderSize)
    throw Error(fmt::format("{} size {}x{} is outside 1..{}", what, width, height, Renderer::kMaxRenderSize));
}

}  // namespace render

Image front_render(Renderer& renderer, const Mesh& mesh, int size, int supersample) {
  const int k = supersample, wide = size * k;
  if (k < 1 || wide > Renderer::kMaxRenderSize)
    throw Error(fmt::format("front render {} px supersampled {}x is outside 1..{} px", size, k,
                            Renderer::kMaxRenderSize));
  const Image rgb = renderer.shaded(mesh, front_view(), wide, wide);
  Image gray(size, size, 1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      float sum = 0.0f;
      for (int dy = 0; dy < k; ++dy)
        for (int dx = 0; dx < k; ++dx) {
          const uint8_t* p = &rgb.pixels[3 * static_cast<size_t>((y * k + dy) * wide + x * k + dx)];
          sum += 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];  // Rec. 601 luminance
        }
      gray.pixels[static_cast<size_t>(y * size + x)] =
          static_cast<uint8_t>(std::lround(std::min(sum / static_cast<float>(k * k), 255.0f)));
    }
  return gray;
}

}  // namespace procspace
