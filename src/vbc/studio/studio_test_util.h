// Test helpers for the studio: the sample actor (built once per process when its mesh is
// installed), pose edits in world terms, and image statistics.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/body/actor.h"

namespace vbc::testing {

// The sample actor, or nullptr when the MakeHuman mesh of assimp-testmodels is absent.
inline const Actor* StudioSampleActor() {
  static const std::unique_ptr<Actor> actor = []() -> std::unique_ptr<Actor> {
    const SampleActorOptions options;
    if (!std::filesystem::exists(options.mesh_file)) return nullptr;
    return std::make_unique<Actor>(BuildSampleActor(options, nullptr));
  }();
  return actor.get();
}

#define VBC_REQUIRE_SAMPLE_ACTOR()                                                        \
  const Actor* actor_ptr = ::vbc::testing::StudioSampleActor();                           \
  if (actor_ptr == nullptr) GTEST_SKIP() << "sample actor mesh absent: "                  \
                                         << ::vbc::SampleActorOptions{}.mesh_file;       \
  const Actor& actor = *actor_ptr

inline int CanonicalJointIndex(const Actor& actor, CanonicalJoint joint) {
  return actor.canonical_joints[static_cast<int>(joint)];
}

// Rotates joint `joint` (and its subtree) about its origin by `world_rotation`, keeping its
// parent: pose_rot' = (world_parent rest_rot)^-1 Q (world_parent rest_rot) pose_rot.
inline void RotateJointInWorld(const Skeleton& skeleton, int joint, const Quatd& world_rotation,
                               Pose* pose) {
  const std::vector<Rigid3d> world = ForwardKinematics(skeleton, *pose);
  const int parent = skeleton.parents[joint];
  const Quatd parent_rot = parent >= 0 ? Quatd(world[parent].linear()) : Quatd::Identity();
  const Quatd frame = parent_rot * skeleton.rest_rotations[joint];
  pose->rotations[joint] = (frame.inverse() * world_rotation * frame * pose->rotations[joint]).normalized();
}

// Bends the child bone of `joint` (joint -> child joint) by `degrees` toward `toward` (world).
inline void BendJointToward(const Actor& actor, CanonicalJoint joint, CanonicalJoint child,
                            const Vec3d& toward, double degrees, Pose* pose) {
  const int j = CanonicalJointIndex(actor, joint);
  const int c = CanonicalJointIndex(actor, child);
  const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, *pose);
  const Vec3d bone = (world[c].translation() - world[j].translation()).normalized();
  const Vec3d axis = bone.cross(toward).normalized();
  RotateJointInWorld(actor.skeleton, j, Quatd(Eigen::AngleAxisd(degrees * M_PI / 180, axis)), pose);
}

// Writes an image under $VBC_STUDIO_IMAGES (when set) for looking at.
inline void MaybeWriteImage(const std::string& name, const cv::Mat& image) {
  if (const char* dir = std::getenv("VBC_STUDIO_IMAGES")) {
    std::filesystem::create_directories(dir);
    cv::imwrite((std::filesystem::path(dir) / name).string(), image);
  }
}

}  // namespace vbc::testing
