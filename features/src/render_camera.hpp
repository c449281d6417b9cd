// Backend-independent parts of rendering: bounding sphere, camera matrices and argument checks.
#pragma once
#include <Eigen/Core>

#include "procspace/features/renderer.hpp"
#include "procspace/models/mesh.hpp"

namespace procspace::render {

struct BoundingSphere {
  Eigen::Vector3f center;  // centre of the axis-aligned bounding box
  float radius = 0.0f;     // distance from center to the farthest vertex
};

// Throws Error if the mesh is empty, fails validate(), or has all its vertices at one point.
BoundingSphere bounding_sphere(const Mesh& mesh);

// Column-major 4x4 matrices in OpenGL conventions (eye looks down -Z).
struct Camera {
  Eigen::Matrix4f model_view;
  Eigen::Matrix4f projection;
};

// Camera whose frustum holds the sphere with `margin` (1 = tangent to the frame's shorter side).
// Throws Error if the view's direction is zero or not finite, or up is parallel to it.
Camera fit_camera(const View& view, const BoundingSphere& sphere, int width, int height, float margin);

// Throws Error naming `what` unless 1 <= width, height <= Renderer::kMaxRenderSize.
void check_size(int width, int height, const char* what);

}  // namespace procspace::render
