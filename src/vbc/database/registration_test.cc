#include "vbc/database/registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vbc {
namespace {

// A standing body at rest: faces +Z, its left is +X, pelvis at height 1, with some asymmetric
// arm/leg offsets so the joints are not symmetric.
CanonicalJointPositions RestBody() {
  CanonicalJointPositions j;
  auto set = [&](CanonicalJoint c, double x, double y, double z) {
    j[static_cast<int>(c)] = Vec3d(x, y, z);
  };
  set(CanonicalJoint::kPelvis, 0, 1.0, 0);
  set(CanonicalJoint::kChest, 0, 1.3, 0.02);
  set(CanonicalJoint::kNeck, 0, 1.5, 0);
  set(CanonicalJoint::kHead, 0, 1.65, 0.05);
  set(CanonicalJoint::kLeftShoulder, 0.18, 1.45, 0);
  set(CanonicalJoint::kLeftElbow, 0.45, 1.42, 0.05);
  set(CanonicalJoint::kLeftWrist, 0.7, 1.4, 0.2);
  set(CanonicalJoint::kRightShoulder, -0.18, 1.45, 0);
  set(CanonicalJoint::kRightElbow, -0.3, 1.2, 0.1);
  set(CanonicalJoint::kRightWrist, -0.35, 1.0, 0.3);
  set(CanonicalJoint::kLeftHip, 0.1, 0.95, 0);
  set(CanonicalJoint::kLeftKnee, 0.12, 0.5, 0.1);
  set(CanonicalJoint::kLeftAnkle, 0.12, 0.08, 0);
  set(CanonicalJoint::kRightHip, -0.1, 0.95, 0);
  set(CanonicalJoint::kRightKnee, -0.11, 0.5, -0.05);
  set(CanonicalJoint::kRightAnkle, -0.12, 0.1, -0.2);
  return j;
}

CanonicalJointPositions Transformed(const Rigid3d& t, const CanonicalJointPositions& joints) {
  CanonicalJointPositions out;
  for (int i = 0; i < kNumCanonicalJoints; ++i) out[i] = t * joints[i];
  return out;
}

Rigid3d TurnAboutY(double angle_rad, const Vec3d& translation) {
  Rigid3d t = Rigid3d::Identity();
  t.linear() = Eigen::AngleAxisd(angle_rad, Vec3d::UnitY()).toRotationMatrix();
  t.translation() = translation;
  return t;
}

TEST(RegistrationTest, RestBodyFacesPlusZ) {
  const CanonicalJointPositions body = RestBody();
  EXPECT_LT((BodyFacingInWorld(body) - Vec3d(0, 0, 1)).norm(), 1e-12);
  // Already facing +Z: registration is a pure translation of the pelvis to the origin.
  const Rigid3d t = RegistrationTransform(body);
  EXPECT_LT((t.linear() - Mat3d::Identity()).norm(), 1e-12);
  EXPECT_LT((t * body[0]).norm(), 1e-12);
}

TEST(RegistrationTest, BodyFacingPlusXIsTurnedToPlusZ) {
  // Turning the rest body by +90 degrees about +Y makes it face +X (R_y(90) maps +Z to +X).
  const CanonicalJointPositions body = Transformed(TurnAboutY(M_PI / 2, Vec3d(2, 0, -1)), RestBody());
  EXPECT_LT((BodyFacingInWorld(body) - Vec3d(1, 0, 0)).norm(), 1e-12);
  const Rigid3d registered_from_world = RegistrationTransform(body);
  // The world's +X (the body's forward) becomes +Z; the pelvis goes to the origin.
  EXPECT_LT((registered_from_world.linear() * Vec3d(1, 0, 0) - Vec3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((registered_from_world * body[0]).norm(), 1e-12);
  // The registered joints equal the rest body's, pelvis-centred.
  const RegisteredFrame frame = RegisterFrame(body, Vec3d(2, 1.5, 3));
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    EXPECT_LT((frame.joints[j].cast<double>() - (RestBody()[j] - RestBody()[0])).norm(), 1e-6);
  }
  // A camera 3 m in front of the body (world +X) ends up 3 m along registered +Z.
  const Vec3d camera_in_world = body[0] + Vec3d(3, 0.5, 0);
  const RegisteredFrame in_front = RegisterFrame(body, camera_in_world);
  EXPECT_LT((in_front.camera_center.cast<double>() - Vec3d(0, 0.5, 3)).norm(), 1e-6);
}

TEST(RegistrationTest, KnownTurnAngles) {
  for (double deg : {0.0, 30.0, 90.0, 135.0, 180.0, -100.0}) {
    const double a = deg * M_PI / 180;
    const CanonicalJointPositions body = Transformed(TurnAboutY(a, Vec3d::Zero()), RestBody());
    const Vec3d facing = BodyFacingInWorld(body);
    EXPECT_LT((facing - Vec3d(std::sin(a), 0, std::cos(a))).norm(), 1e-12) << deg;
  }
}

TEST(RegistrationTest, InvariantUnderWorldMotionAboutVertical) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), offset(-5, 5);
  const CanonicalJointPositions body = Transformed(TurnAboutY(0.4, Vec3d(0.3, 0, 1)), RestBody());
  const Vec3d camera(3, 1.7, -2);
  const Rigid3d reference = RegistrationTransform(body);
  for (int trial = 0; trial < 20; ++trial) {
    const Rigid3d world_motion =
        TurnAboutY(angle(rng), Vec3d(offset(rng), offset(rng), offset(rng)));
    const CanonicalJointPositions moved = Transformed(world_motion, body);
    const Rigid3d t = RegistrationTransform(moved);
    // Registered coordinates of every joint and of the camera are unchanged (double precision).
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      EXPECT_LT((t * moved[j] - reference * body[j]).norm(), 1e-9);
    }
    EXPECT_LT((t * (world_motion * camera) - reference * camera).norm(), 1e-9);
  }
}

TEST(RegistrationTest, LyingOnTheSideUsesTheSpine) {
  // Roll the rest body 90 degrees about +Z (it lies on its right side): left becomes +Y.
  Rigid3d roll = Rigid3d::Identity();
  roll.linear() = Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitZ()).toRotationMatrix();
  const CanonicalJointPositions lying = Transformed(roll, RestBody());
  const Vec3d facing = BodyFacingInWorld(lying);
  EXPECT_NEAR(facing.norm(), 1.0, 1e-12);
  EXPECT_NEAR(facing.y(), 0.0, 1e-12);
  EXPECT_LT((facing - Vec3d(-1, 0, 0)).norm(), 1e-12);  // the spine points to -X
}

}  // namespace
}  // namespace vbc
