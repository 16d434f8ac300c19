#include "vbc/database/registration.h"

#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

constexpr double kMinHorizontal = 0.2;  // see the header: below this the spine gives the facing

const Vec3d& J(const CanonicalJointPositions& joints, CanonicalJoint joint) {
  return joints[static_cast<int>(joint)];
}

Vec3d Horizontal(const Vec3d& v) { return Vec3d(v.x(), 0.0, v.z()); }

}  // namespace

Vec3d BodyFacingInWorld(const CanonicalJointPositions& joints) {
  for (const Vec3d& p : joints) {
    if (!p.allFinite()) throw InputError("registration: a canonical joint position is not finite");
  }
  const Vec3d up(0, 1, 0);
  const Vec3d left = (J(joints, CanonicalJoint::kLeftHip) - J(joints, CanonicalJoint::kRightHip)) +
                     (J(joints, CanonicalJoint::kLeftShoulder) -
                      J(joints, CanonicalJoint::kRightShoulder));
  const Vec3d left_h = Horizontal(left);
  if (left_h.norm() > kMinHorizontal * left.norm() && left_h.norm() > 1e-12) {
    return left_h.cross(up).normalized();
  }
  // Lying on the side: the spine is (nearly) horizontal and points where the front would face.
  const Vec3d spine_h =
      Horizontal(J(joints, CanonicalJoint::kNeck) - J(joints, CanonicalJoint::kPelvis));
  if (spine_h.norm() > 1e-12) return spine_h.normalized();
  throw InputError(
      "registration: hips, shoulders and spine give no horizontal direction (degenerate pose)");
}

Rigid3d RegistrationTransform(const CanonicalJointPositions& joints) {
  const Vec3d forward = BodyFacingInWorld(joints);
  const double theta = std::atan2(forward.x(), forward.z());
  Rigid3d registered_from_world = Rigid3d::Identity();
  registered_from_world.linear() = Eigen::AngleAxisd(-theta, Vec3d::UnitY()).toRotationMatrix();
  registered_from_world.translation() =
      -(registered_from_world.linear() * J(joints, CanonicalJoint::kPelvis));
  return registered_from_world;
}

RegisteredFrame RegisterFrame(const CanonicalJointPositions& joints,
                              const Vec3d& camera_center_in_world) {
  const Rigid3d registered_from_world = RegistrationTransform(joints);
  RegisteredFrame frame;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    frame.joints[j] = (registered_from_world * joints[j]).cast<float>();
  }
  frame.camera_center = (registered_from_world * camera_center_in_world).cast<float>();
  return frame;
}

}  // namespace vbc
