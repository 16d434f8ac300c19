#include "vbc/camera/world_axes.h"

#include <cmath>

#include <fmt/format.h>

#include "vbc/util/exception.h"

namespace vbc {

Vec3d AxisFromName(const std::string& name, const std::string& what) {
  if (name.size() == 2 && (name[0] == '+' || name[0] == '-')) {
    const double sign = name[0] == '+' ? 1 : -1;
    if (name[1] == 'x') return sign * Vec3d::UnitX();
    if (name[1] == 'y') return sign * Vec3d::UnitY();
    if (name[1] == 'z') return sign * Vec3d::UnitZ();
  }
  VBC_THROW_INPUT("{} = '{}': not an axis (one of +x, -x, +y, -y, +z, -z)", what, name);
}

std::string NearestAxisName(const Vec3d& direction) {
  int axis = 0;
  direction.cwiseAbs().maxCoeff(&axis);
  return fmt::format("{}{}", direction[axis] < 0 ? '-' : '+', "xyz"[axis]);
}

UpAxisEstimate DetectUpAxis(const std::vector<Camera>& cameras) {
  if (cameras.empty()) throw InputError("up-axis detection: the calibration has no cameras");
  UpAxisEstimate estimate;
  estimate.mean_up = Vec3d::Zero();
  for (const Camera& camera : cameras) {
    // The camera frame's -Y (image up) in world coordinates: minus the second row of R.
    estimate.mean_up -= camera.cam_from_world.linear().row(1).transpose().normalized();
  }
  estimate.mean_up /= static_cast<double>(cameras.size());
  estimate.agreement = estimate.mean_up.norm();
  estimate.axis = NearestAxisName(estimate.mean_up);
  return estimate;
}

Mat3d YUpFromWorld(const Vec3d& up) {
  const Vec3d u = up.normalized();
  if (u.y() < -1 + 1e-12) return Eigen::AngleAxisd(M_PI, Vec3d::UnitX()).toRotationMatrix();
  return Quatd::FromTwoVectors(u, Vec3d::UnitY()).toRotationMatrix();
}

void RotateWorld(const Mat3d& new_from_old, std::vector<Camera>* cameras) {
  Rigid3d old_from_new = Rigid3d::Identity();
  old_from_new.linear() = new_from_old.transpose();
  for (Camera& camera : *cameras) camera.cam_from_world = camera.cam_from_world * old_from_new;
}

}  // namespace vbc
