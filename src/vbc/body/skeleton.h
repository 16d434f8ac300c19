// Skeleton: joint hierarchy with a rest pose, and poses with forward kinematics.
//
// Joint j's transform relative to its parent in pose P is
//   parent_from_joint(P) = Translation(t_j) * rest_rotation_j * P.rotations[j]
// with t_j = rest_offset_j, except for the root, whose translation is P.root_translation.
// Joints are stored parents-first (parents[j] < j), so one forward pass computes world transforms.
#pragma once

#include <string>
#include <vector>

#include "vbc/geometry/types.h"

namespace vbc {

struct Skeleton {
  std::vector<std::string> joint_names;
  std::vector<int> parents;              // -1 for the root (exactly one root, joint 0)
  std::vector<Vec3d> rest_offsets;       // joint origin in the parent's frame, metres
  std::vector<Quatd> rest_rotations;     // joint frame in the parent's frame at rest

  int num_joints() const { return static_cast<int>(joint_names.size()); }
  // Index of a joint by exact name, or -1.
  int FindJoint(const std::string& name) const;
  std::vector<std::vector<int>> Children() const;
  // Throws LogicError unless sizes agree, joint 0 is the only root and parents precede children.
  void Validate() const;
};

// A pose: per-joint rotation relative to the rest rotation, and the root's translation.
struct Pose {
  std::vector<Quatd> rotations;
  Vec3d root_translation = Vec3d::Zero();
};

// The rest pose (identity rotations, root at its rest offset).
Pose RestPose(const Skeleton& skeleton);

// world_from_joint for every joint.
std::vector<Rigid3d> ForwardKinematics(const Skeleton& skeleton, const Pose& pose);
std::vector<Rigid3d> RestWorldFromJoint(const Skeleton& skeleton);

// Joint origins in world coordinates.
std::vector<Vec3d> JointPositions(const std::vector<Rigid3d>& world_from_joint);

// Skinning matrices: world_from_joint(pose) * joint_from_world(rest), as float for the skinning
// kernel.
std::vector<Affine3f> SkinningTransforms(const Skeleton& skeleton, const Pose& pose);

// Pose whose joints have the given world rotations (joint frames) and root translation;
// the inverse of ForwardKinematics' rotation part.
Pose PoseFromWorldRotations(const Skeleton& skeleton, const std::vector<Quatd>& world_rotations,
                            const Vec3d& root_translation);

}  // namespace vbc
