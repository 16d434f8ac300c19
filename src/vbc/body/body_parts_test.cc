#include "vbc/body/body_parts.h"

#include <gtest/gtest.h>

#include "vbc/body/joint_names.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

Skeleton SkeletonWithNames(const std::vector<std::string>& names,
                           const std::vector<int>& parents) {
  Skeleton s;
  s.joint_names = names;
  s.parents = parents;
  s.rest_offsets.assign(names.size(), Vec3d(0, 0.1, 0));
  s.rest_rotations.assign(names.size(), Quatd::Identity());
  return s;
}

const std::vector<std::string> kMb = {
    "Hips", "LHipJoint", "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase", "RHipJoint",
    "RightUpLeg", "RightLeg", "RightFoot", "RightToeBase", "LowerBack", "Spine", "Spine1", "Neck",
    "Neck1", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingerBase",
    "LeftHandFinger1", "LThumb", "RightShoulder", "RightArm", "RightForeArm", "RightHand",
    "RightFingerBase", "RightHandIndex1", "RThumb"};
const std::vector<int> kMbParents = {-1, 0, 1, 2, 3, 4, 0, 6, 7, 8, 9, 0, 11, 12, 13, 14,
                                     15, 13, 17, 18, 19, 20, 21, 20, 13, 24, 25, 26, 27, 28, 27};

TEST(BodyParts, CmuMbCanonicalJointsAndParts) {
  const Skeleton s = SkeletonWithNames(kMb, kMbParents);
  std::string convention;
  const CanonicalJointMap map = MapCanonicalJoints(s, "test", &convention);
  EXPECT_EQ(convention, "cmu_mb");
  EXPECT_EQ(s.joint_names[map[static_cast<int>(CanonicalJoint::kLeftElbow)]], "LeftForeArm");
  EXPECT_EQ(s.joint_names[map[static_cast<int>(CanonicalJoint::kChest)]], "Spine1");
  const std::vector<uint8_t> parts = JointBodyParts(s, map);
  auto part = [&](const char* name) { return static_cast<BodyPart>(parts[s.FindJoint(name)]); };
  EXPECT_EQ(part("LeftShoulder"), BodyPart::kChest);  // clavicle
  EXPECT_EQ(part("LeftArm"), BodyPart::kLeftUpperArm);
  EXPECT_EQ(part("LThumb"), BodyPart::kLeftHand);
  EXPECT_EQ(part("LHipJoint"), BodyPart::kAbdomen);
  EXPECT_EQ(part("RightToeBase"), BodyPart::kRightFoot);
  EXPECT_EQ(part("Neck1"), BodyPart::kNeck);
}

TEST(BodyParts, MissingCanonicalJointsAreListed) {
  const Skeleton s = SkeletonWithNames({"Hips", "Spine1", "Neck"}, {-1, 0, 1});
  try {
    MapCanonicalJoints(s, "actor.glb");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("actor.glb"), std::string::npos);
    EXPECT_NE(m.find("left_elbow (LeftForeArm)"), std::string::npos);
    EXPECT_EQ(m.find("pelvis"), std::string::npos);
  }
}

TEST(JointNames, UnknownJointsAreListedUnlessMappedExplicitly) {
  const std::vector<std::string> names = {"Hips", "LeftUpLeg", "Tail1", "Tail2"};
  try {
    MapJointsToHub(names, {}, "x.bvh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("Tail1, Tail2"), std::string::npos);
  }
  const auto map = MapJointsToHub(names, {{"Tail1", ""}, {"Tail2", ""}}, "x.bvh");
  EXPECT_EQ(map.at("LeftUpLeg"), "LeftUpLeg");
  EXPECT_EQ(map.at("Tail1"), "");
}

TEST(JointNames, DetectsEachConvention) {
  EXPECT_EQ(DetectJointConvention({"Hips", "LeftHip", "LeftKnee", "lowerback", "Chest2"}), "cmu_3dsmax");
  EXPECT_EQ(DetectJointConvention({"Hips", "Ab", "Chest", "LeftToes"}), "boxing_toes");
  EXPECT_EQ(DetectJointConvention({"Hips", "CS_BVH", "LeftHip"}), "cmu_19j");
  EXPECT_EQ(DetectJointConvention(kMb), "cmu_mb");
}

}  // namespace
}  // namespace vbc
