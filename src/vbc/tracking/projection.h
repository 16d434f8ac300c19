// Projection of a world point into a camera with the derivative the tracker's terms need.
#pragma once

#include "vbc/camera/camera.h"

namespace vbc {

// Pixel of `point_in_world` in `camera` (lens distortion included, as Camera::Project) and
// d pixel / d point (2 x 3). Returns false when the point is behind the camera.
bool ProjectWithJacobian(const Camera& camera, const Vec3d& point_in_world, Vec2d* pixel,
                         Eigen::Matrix<double, 2, 3>* jacobian);

// Huber's robust cost applied to one residual: returns r' with r'^2 / 2 = huber(r) and sets
// `*slope` = dr'/dr, so a Jacobian row is scaled by it. `delta` > 0, in the residual's unit.
inline double HuberResidual(double r, double delta, double* slope) {
  const double a = r < 0 ? -r : r;
  if (a <= delta) {
    *slope = 1;
    return r;
  }
  const double rr = std::sqrt(2 * delta * a - delta * delta);
  *slope = delta / rr;
  return r < 0 ? -rr : rr;
}

}  // namespace vbc
