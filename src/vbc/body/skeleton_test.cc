#include "vbc/body/skeleton.h"

#include <gtest/gtest.h>

namespace vbc {
namespace {

// A three-joint chain along +X with 1 m bones.
Skeleton Chain() {
  Skeleton s;
  s.joint_names = {"a", "b", "c"};
  s.parents = {-1, 0, 1};
  s.rest_offsets = {Vec3d(0, 1, 0), Vec3d(1, 0, 0), Vec3d(1, 0, 0)};
  s.rest_rotations.assign(3, Quatd::Identity());
  return s;
}

TEST(Skeleton, ForwardKinematicsMatchesHandComputedChain) {
  const Skeleton s = Chain();
  Pose pose = RestPose(s);
  // Bend joint b by 90 degrees about +Z: c moves from (2,1,0) to (1,2,0).
  pose.rotations[1] = Quatd(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitZ()));
  const std::vector<Vec3d> p = JointPositions(ForwardKinematics(s, pose));
  EXPECT_TRUE(p[0].isApprox(Vec3d(0, 1, 0)));
  EXPECT_TRUE(p[1].isApprox(Vec3d(1, 1, 0)));
  EXPECT_TRUE(p[2].isApprox(Vec3d(1, 2, 0), 1e-12));
  // Root rotation of 180 degrees about +Y then mirrors the chain in x.
  pose.rotations[0] = Quatd(Eigen::AngleAxisd(M_PI, Vec3d::UnitY()));
  const std::vector<Vec3d> q = JointPositions(ForwardKinematics(s, pose));
  EXPECT_NEAR((q[2] - Vec3d(-1, 2, 0)).norm(), 0, 1e-12);
}

TEST(Skeleton, PoseFromWorldRotationsInvertsForwardKinematics) {
  Skeleton s = Chain();
  s.rest_rotations[1] = Quatd(Eigen::AngleAxisd(0.3, Vec3d::UnitX()));
  Pose pose = RestPose(s);
  pose.rotations[0] = Quatd(Eigen::AngleAxisd(0.7, Vec3d(1, 1, 0).normalized()));
  pose.rotations[2] = Quatd(Eigen::AngleAxisd(-0.4, Vec3d::UnitZ()));
  const std::vector<Rigid3d> w = ForwardKinematics(s, pose);
  std::vector<Quatd> world_rotations;
  for (const Rigid3d& t : w) world_rotations.emplace_back(t.linear());
  const Pose back = PoseFromWorldRotations(s, world_rotations, pose.root_translation);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(back.rotations[j].isApprox(pose.rotations[j], 1e-12) ||
                                          back.rotations[j].coeffs().isApprox(-pose.rotations[j].coeffs(), 1e-12));
}

}  // namespace
}  // namespace vbc
