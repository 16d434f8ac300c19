// The 16 canonical retrieval joints and the 16 body parts (DESIGN.md §3).
//
// Canonical joints are defined by hub names (joint_names.h): pelvis = Hips, chest = Spine1,
// neck = Neck, head = Head, shoulder = LeftArm/RightArm (upper-arm root), elbow = *ForeArm,
// wrist = *Hand, hip = *UpLeg, knee = *Leg, ankle = *Foot.
// Body part of a skeleton joint: the part whose bone starts at its nearest canonical ancestor
// (itself included): pelvis -> abdomen, chest -> chest, shoulder -> upper arm, and so on.
// A vertex's part is that of its dominant joint.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vbc/body/mesh.h"
#include "vbc/body/skeleton.h"
#include "vbc/body/skinning.h"

namespace vbc {

enum class CanonicalJoint : int {
  kPelvis, kChest, kNeck, kHead,
  kLeftShoulder, kLeftElbow, kLeftWrist, kRightShoulder, kRightElbow, kRightWrist,
  kLeftHip, kLeftKnee, kLeftAnkle, kRightHip, kRightKnee, kRightAnkle,
};
inline constexpr int kNumCanonicalJoints = 16;
using CanonicalJointMap = std::array<int, kNumCanonicalJoints>;  // skeleton joint per canonical

enum class BodyPart : uint8_t {
  kHead, kNeck, kChest, kAbdomen,
  kLeftUpperArm, kLeftForearm, kLeftHand, kRightUpperArm, kRightForearm, kRightHand,
  kLeftThigh, kLeftShin, kLeftFoot, kRightThigh, kRightShin, kRightFoot,
};
inline constexpr int kNumBodyParts = 16;
inline constexpr uint8_t kNoBodyPart = 255;

const char* CanonicalJointName(CanonicalJoint joint);  // "pelvis", "left_elbow", ...
const char* CanonicalJointHubName(CanonicalJoint joint);  // "Hips", "LeftForeArm", ...
const char* BodyPartName(BodyPart part);             // "head", "left_forearm", ...
// Throws InputError listing the accepted names.
BodyPart BodyPartFromName(const std::string& name);

// The part whose bone starts at a canonical joint (pelvis -> abdomen, ...).
BodyPart PartOfCanonicalJoint(CanonicalJoint joint);

// Connected part pairs whose boundaries are blended by the warp (DESIGN.md §3).
const std::vector<std::pair<BodyPart, BodyPart>>& ConnectedBodyParts();

// Finds the 16 canonical joints in a skeleton through its naming convention (or `explicit_map`,
// joint name -> hub name). Throws InputError naming the missing canonical joints.
CanonicalJointMap MapCanonicalJoints(const Skeleton& skeleton, const std::string& source,
                                     std::string* convention = nullptr);

// Body part of every skeleton joint (kNoBodyPart above the pelvis, which cannot happen for a
// skeleton rooted at the pelvis).
std::vector<uint8_t> JointBodyParts(const Skeleton& skeleton, const CanonicalJointMap& canonical);

// Per-vertex labels from dominant joints; per-face labels by majority of the three vertices.
std::vector<uint8_t> VertexBodyParts(const SkinWeights& weights,
                                     const std::vector<uint8_t>& joint_parts);
std::vector<uint8_t> FaceBodyParts(const Mesh& mesh, const std::vector<uint8_t>& vertex_parts);

// Head facets: faces labelled head. Face facets: head facets on the front of the head (rest normal
// within ~60 degrees of +Z and in front of the head joint).
void HeadAndFaceFacets(const Mesh& rest_mesh, const std::vector<uint8_t>& face_parts,
                       const Vec3d& head_joint_in_world, std::vector<int>* head_faces,
                       std::vector<int>* face_faces);

}  // namespace vbc
