#include "procspace/features/light_field.hpp"

#include <fmt/format.h>

#include <cmath>

#include "procspace/models/error.hpp"

namespace procspace {

const std::array<Eigen::Vector3f, 20>& dodecahedron_directions() {
  static const std::array<Eigen::Vector3f, 20> kDirections = [] {
    const float phi = (1.0f + std::sqrt(5.0f)) / 2.0f, inv = 1.0f / phi;
    std::array<Eigen::Vector3f, 20> d;
    int i = 0;
    for (float a : {1.0f, -1.0f})
      for (float b : {1.0f, -1.0f}) {
        for (float c : {1.0f, -1.0f}) d[i++] = Eigen::Vector3f(a, b, c);
        d[i++] = Eigen::Vector3f(0.0f, a * inv, b * phi);
        d[i++] = Eigen::Vector3f(a * inv, b * phi, 0.0f);
        d[i++] = Eigen::Vector3f(a * phi, 0.0f, b * inv);
      }
    for (Eigen::Vector3f& v : d) v.normalize();
    return d;
  }();
  return kDirections;
}

const std::array<View, kLightFieldViews>& light_field_views() {
  static const std::array<View, kLightFieldViews> kViews = [] {
    const Eigen::Vector3f side(0.1f, 1.0f, 0.3f);  // v . side != 0 for every vertex
    std::array<View, kLightFieldViews> views;
    int i = 0;
    for (const Eigen::Vector3f& d : dodecahedron_directions()) {
      if (d.dot(side) <= 0.0f) continue;
      const Eigen::Vector3f up = (Eigen::Vector3f::UnitY() - d.y() * d).normalized();
      views.at(i++) = View{d, up, true};
    }
    return views;
  }();
  return kViews;
}

std::vector<Image> light_field_silhouettes(Renderer& renderer, const Mesh& mesh, int views, int size) {
  if (views < 1 || views > kLightFieldViews)
    throw Error(fmt::format("light field view count {} is outside 1..{}", views, kLightFieldViews));
  if (size < 1 || size > kMaxLightFieldSize)
    throw Error(fmt::format("light field silhouette size {} is outside 1..{}", size, kMaxLightFieldSize));
  return renderer.silhouettes(mesh, {light_field_views().begin(), light_field_views().begin() + views}, size);
}

}  // namespace procspace
