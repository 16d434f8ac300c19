#include "vbc/tracking/projection.h"

namespace vbc {

bool ProjectWithJacobian(const Camera& camera, const Vec3d& point_in_world, Vec2d* pixel,
                         Eigen::Matrix<double, 2, 3>* jacobian) {
  const Vec3d p = camera.cam_from_world * point_in_world;
  if (p.z() <= 1e-9) return false;
  const double inv_z = 1.0 / p.z();
  const Vec2d n(p.x() * inv_z, p.y() * inv_z);
  // d normalized / d camera point.
  Eigen::Matrix<double, 2, 3> dn;
  dn << inv_z, 0, -n.x() * inv_z, 0, inv_z, -n.y() * inv_z;
  Eigen::Matrix2d dd = Eigen::Matrix2d::Identity();
  Vec2d d = n;
  if (camera.HasDistortion()) {
    const auto& k = camera.dist;  // k1 k2 p1 p2 k3
    const double x = n.x(), y = n.y(), r2 = x * x + y * y;
    const double radial = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4]));
    const double dradial = k[0] + r2 * (2 * k[1] + 3 * r2 * k[4]);  // d radial / d r2
    d.x() = x * radial + 2 * k[2] * x * y + k[3] * (r2 + 2 * x * x);
    d.y() = y * radial + k[2] * (r2 + 2 * y * y) + 2 * k[3] * x * y;
    dd(0, 0) = radial + x * dradial * 2 * x + 2 * k[2] * y + k[3] * 6 * x;
    dd(0, 1) = x * dradial * 2 * y + 2 * k[2] * x + k[3] * 2 * y;
    dd(1, 0) = y * dradial * 2 * x + k[2] * 2 * x + 2 * k[3] * y;
    dd(1, 1) = radial + y * dradial * 2 * y + k[2] * 6 * y + 2 * k[3] * x;
  }
  *pixel = Vec2d(camera.fx * d.x() + camera.cx, camera.fy * d.y() + camera.cy);
  if (jacobian != nullptr) {
    Eigen::Matrix2d f = Eigen::Matrix2d::Zero();
    f(0, 0) = camera.fx;
    f(1, 1) = camera.fy;
    *jacobian = f * dd * dn * camera.cam_from_world.linear();
  }
  return true;
}

}  // namespace vbc
