// Dynamic-size latent points for tests (fixed-size Eigen temporaries assigned to VectorXf trip GCC 12's
// -Warray-bounds at -O2).
#pragma once
#include <Eigen/Core>

namespace procspace {

inline Eigen::VectorXf vec3(float x, float y, float z) {
  Eigen::VectorXf v(3);
  v << x, y, z;
  return v;
}

}  // namespace procspace
