#include "vbc/body/skeleton.h"

#include "vbc/util/exception.h"

namespace vbc {

int Skeleton::FindJoint(const std::string& name) const {
  for (int j = 0; j < num_joints(); ++j) {
    if (joint_names[j] == name) return j;
  }
  return -1;
}

std::vector<std::vector<int>> Skeleton::Children() const {
  std::vector<std::vector<int>> children(num_joints());
  for (int j = 1; j < num_joints(); ++j) children[parents[j]].push_back(j);
  return children;
}

void Skeleton::Validate() const {
  const size_t n = joint_names.size();
  VBC_CHECK(n > 0);
  VBC_CHECK_EQ(parents.size(), n);
  VBC_CHECK_EQ(rest_offsets.size(), n);
  VBC_CHECK_EQ(rest_rotations.size(), n);
  VBC_CHECK_EQ(parents[0], -1);
  for (size_t j = 1; j < n; ++j) {
    VBC_CHECK_GE(parents[j], 0);
    VBC_CHECK_LT(parents[j], static_cast<int>(j));
  }
}

Pose RestPose(const Skeleton& skeleton) {
  Pose pose;
  pose.rotations.assign(skeleton.num_joints(), Quatd::Identity());
  pose.root_translation = skeleton.rest_offsets.empty() ? Vec3d::Zero() : skeleton.rest_offsets[0];
  return pose;
}

std::vector<Rigid3d> ForwardKinematics(const Skeleton& skeleton, const Pose& pose) {
  const int n = skeleton.num_joints();
  VBC_CHECK_EQ(static_cast<int>(pose.rotations.size()), n);
  std::vector<Rigid3d> world_from_joint(n);
  for (int j = 0; j < n; ++j) {
    Rigid3d parent_from_joint = Rigid3d::Identity();
    parent_from_joint.translation() = j == 0 ? pose.root_translation : skeleton.rest_offsets[j];
    parent_from_joint.linear() =
        (skeleton.rest_rotations[j] * pose.rotations[j]).normalized().toRotationMatrix();
    world_from_joint[j] =
        j == 0 ? parent_from_joint : world_from_joint[skeleton.parents[j]] * parent_from_joint;
  }
  return world_from_joint;
}

std::vector<Rigid3d> RestWorldFromJoint(const Skeleton& skeleton) {
  return ForwardKinematics(skeleton, RestPose(skeleton));
}

std::vector<Vec3d> JointPositions(const std::vector<Rigid3d>& world_from_joint) {
  std::vector<Vec3d> positions(world_from_joint.size());
  for (size_t j = 0; j < world_from_joint.size(); ++j) positions[j] = world_from_joint[j].translation();
  return positions;
}

std::vector<Affine3f> SkinningTransforms(const Skeleton& skeleton, const Pose& pose) {
  const std::vector<Rigid3d> rest = RestWorldFromJoint(skeleton);
  const std::vector<Rigid3d> posed = ForwardKinematics(skeleton, pose);
  std::vector<Affine3f> transforms(rest.size());
  for (size_t j = 0; j < rest.size(); ++j) {
    transforms[j] = Affine3f((posed[j] * rest[j].inverse()).matrix().cast<float>());
  }
  return transforms;
}

Pose PoseFromWorldRotations(const Skeleton& skeleton, const std::vector<Quatd>& world_rotations,
                            const Vec3d& root_translation) {
  const int n = skeleton.num_joints();
  VBC_CHECK_EQ(static_cast<int>(world_rotations.size()), n);
  Pose pose;
  pose.rotations.resize(n);
  pose.root_translation = root_translation;
  for (int j = 0; j < n; ++j) {
    const Quatd parent_world = j == 0 ? Quatd::Identity() : world_rotations[skeleton.parents[j]];
    pose.rotations[j] =
        (skeleton.rest_rotations[j].inverse() * parent_world.inverse() * world_rotations[j])
            .normalized();
  }
  return pose;
}

}  // namespace vbc
