// Cameras of the light field descriptor (Chen et al. 2003): orthographic silhouettes from the vertices of a
// regular dodecahedron around the shape's bounding sphere.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "procspace/features/image.hpp"
#include "procspace/features/renderer.hpp"
#include "procspace/models/mesh.hpp"

namespace procspace {

inline constexpr int kLightFieldViews = 10;
inline constexpr int kMaxLightFieldSize = 256;

// The 20 vertices of a regular dodecahedron, as unit vectors: (+-1, +-1, +-1), (0, +-1/phi, +-phi),
// (+-1/phi, +-phi, 0), (+-phi, 0, +-1/phi), phi = (1 + sqrt 5) / 2, normalized.
const std::array<Eigen::Vector3f, 20>& dodecahedron_directions();

// One vertex of each antipodal pair (antipodal orthographic silhouettes are mirror images): those on the
// side of h = (0.1, 1, 0.3), i.e. the upper hemisphere with ties broken towards +Z, in the order of
// dodecahedron_directions(). Each view's up is world +Y projected onto the image plane (no vertex is
// parallel to Y), so the same shape feature appears at the same place in every shape's silhouette.
const std::array<View, kLightFieldViews>& light_field_views();

// Silhouettes (size x size, 1-channel 0/255) from the first `views` of light_field_views().
// Throws Error if views is outside [1, 10], size outside [1, 256], or the mesh cannot be rendered.
std::vector<Image> light_field_silhouettes(Renderer& renderer, const Mesh& mesh, int views = kLightFieldViews,
                                           int size = 128);

}  // namespace procspace
