#include "vbc/body/body_parts.h"

#include <map>

#include "vbc/body/joint_names.h"
#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

constexpr const char* kCanonicalNames[kNumCanonicalJoints] = {
    "pelvis",         "chest",       "neck",        "head",
    "left_shoulder",  "left_elbow",  "left_wrist",  "right_shoulder",
    "right_elbow",    "right_wrist", "left_hip",    "left_knee",
    "left_ankle",     "right_hip",   "right_knee",  "right_ankle"};
constexpr const char* kCanonicalHub[kNumCanonicalJoints] = {
    "Hips",      "Spine1",      "Neck",      "Head",     "LeftArm",  "LeftForeArm",
    "LeftHand",  "RightArm",    "RightForeArm", "RightHand", "LeftUpLeg", "LeftLeg",
    "LeftFoot",  "RightUpLeg",  "RightLeg",  "RightFoot"};
constexpr const char* kPartNames[kNumBodyParts] = {
    "head",          "neck",          "chest",          "abdomen",
    "left_upper_arm", "left_forearm", "left_hand",      "right_upper_arm",
    "right_forearm", "right_hand",    "left_thigh",     "left_shin",
    "left_foot",     "right_thigh",   "right_shin",     "right_foot"};

}  // namespace

const char* CanonicalJointName(CanonicalJoint joint) { return kCanonicalNames[static_cast<int>(joint)]; }
const char* CanonicalJointHubName(CanonicalJoint joint) { return kCanonicalHub[static_cast<int>(joint)]; }
const char* BodyPartName(BodyPart part) { return kPartNames[static_cast<int>(part)]; }

BodyPart BodyPartFromName(const std::string& name) {
  for (int p = 0; p < kNumBodyParts; ++p) {
    if (name == kPartNames[p]) return static_cast<BodyPart>(p);
  }
  VBC_THROW_INPUT("unknown body part '{}' (expected one of: {})", name,
                  JoinNames(std::vector<std::string>(kPartNames, kPartNames + kNumBodyParts)));
}

BodyPart PartOfCanonicalJoint(CanonicalJoint joint) {
  using C = CanonicalJoint;
  using P = BodyPart;
  switch (joint) {
    case C::kPelvis: return P::kAbdomen;
    case C::kChest: return P::kChest;
    case C::kNeck: return P::kNeck;
    case C::kHead: return P::kHead;
    case C::kLeftShoulder: return P::kLeftUpperArm;
    case C::kLeftElbow: return P::kLeftForearm;
    case C::kLeftWrist: return P::kLeftHand;
    case C::kRightShoulder: return P::kRightUpperArm;
    case C::kRightElbow: return P::kRightForearm;
    case C::kRightWrist: return P::kRightHand;
    case C::kLeftHip: return P::kLeftThigh;
    case C::kLeftKnee: return P::kLeftShin;
    case C::kLeftAnkle: return P::kLeftFoot;
    case C::kRightHip: return P::kRightThigh;
    case C::kRightKnee: return P::kRightShin;
    case C::kRightAnkle: return P::kRightFoot;
  }
  return P::kAbdomen;
}

const std::vector<std::pair<BodyPart, BodyPart>>& ConnectedBodyParts() {
  using P = BodyPart;
  static const std::vector<std::pair<BodyPart, BodyPart>> pairs = {
      {P::kHead, P::kNeck},
      {P::kNeck, P::kChest},
      {P::kChest, P::kAbdomen},
      {P::kChest, P::kLeftUpperArm},
      {P::kChest, P::kRightUpperArm},
      {P::kLeftUpperArm, P::kLeftForearm},
      {P::kRightUpperArm, P::kRightForearm},
      {P::kLeftForearm, P::kLeftHand},
      {P::kRightForearm, P::kRightHand},
      {P::kAbdomen, P::kLeftThigh},
      {P::kAbdomen, P::kRightThigh},
      {P::kLeftThigh, P::kLeftShin},
      {P::kRightThigh, P::kRightShin},
      {P::kLeftShin, P::kLeftFoot},
      {P::kRightShin, P::kRightFoot}};
  return pairs;
}

CanonicalJointMap MapCanonicalJoints(const Skeleton& skeleton, const std::string& source,
                                     std::string* convention) {
  const std::map<std::string, std::string> to_hub =
      MapJointsToHub(skeleton.joint_names, {}, source, convention);
  std::map<std::string, int> hub_to_joint;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    auto it = to_hub.find(skeleton.joint_names[j]);
    if (it != to_hub.end() && !it->second.empty()) hub_to_joint.emplace(it->second, j);
  }
  CanonicalJointMap map{};
  std::vector<std::string> missing;
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    auto it = hub_to_joint.find(kCanonicalHub[c]);
    if (it == hub_to_joint.end()) {
      missing.push_back(std::string(kCanonicalNames[c]) + " (" + kCanonicalHub[c] + ")");
      map[c] = -1;
    } else {
      map[c] = it->second;
    }
  }
  if (!missing.empty()) {
    throw InputError(source, "", "skeleton lacks canonical joint(s): " + JoinNames(missing));
  }
  return map;
}

std::vector<uint8_t> JointBodyParts(const Skeleton& skeleton, const CanonicalJointMap& canonical) {
  std::vector<uint8_t> parts(skeleton.num_joints(), kNoBodyPart);
  std::vector<int> canonical_of_joint(skeleton.num_joints(), -1);
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    if (canonical[c] >= 0) canonical_of_joint[canonical[c]] = c;
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (canonical_of_joint[j] >= 0) {
      parts[j] = static_cast<uint8_t>(
          PartOfCanonicalJoint(static_cast<CanonicalJoint>(canonical_of_joint[j])));
    } else if (skeleton.parents[j] >= 0) {
      parts[j] = parts[skeleton.parents[j]];
    }
  }
  // Joints above the pelvis (a root that is not the pelvis) belong to the abdomen.
  for (uint8_t& p : parts) {
    if (p == kNoBodyPart) p = static_cast<uint8_t>(BodyPart::kAbdomen);
  }
  return parts;
}

std::vector<uint8_t> VertexBodyParts(const SkinWeights& weights,
                                     const std::vector<uint8_t>& joint_parts) {
  const std::vector<int> dominant = weights.DominantJoints();
  std::vector<uint8_t> parts(dominant.size());
  for (size_t v = 0; v < dominant.size(); ++v) parts[v] = joint_parts[dominant[v]];
  return parts;
}

std::vector<uint8_t> FaceBodyParts(const Mesh& mesh, const std::vector<uint8_t>& vertex_parts) {
  std::vector<uint8_t> parts(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const Vec3i& t = mesh.faces[f];
    const uint8_t a = vertex_parts[t[0]], b = vertex_parts[t[1]], c = vertex_parts[t[2]];
    parts[f] = (b == c) ? b : a;  // majority; all different -> first vertex
  }
  return parts;
}

void HeadAndFaceFacets(const Mesh& rest_mesh, const std::vector<uint8_t>& face_parts,
                       const Vec3d& head_joint_in_world, std::vector<int>* head_faces,
                       std::vector<int>* face_faces) {
  head_faces->clear();
  face_faces->clear();
  for (int f = 0; f < rest_mesh.num_faces(); ++f) {
    if (face_parts[f] != static_cast<uint8_t>(BodyPart::kHead)) continue;
    head_faces->push_back(f);
    const Vec3i& t = rest_mesh.faces[f];
    const Vec3f& a = rest_mesh.positions[t[0]];
    const Vec3f& b = rest_mesh.positions[t[1]];
    const Vec3f& c = rest_mesh.positions[t[2]];
    const Vec3f n = (b - a).cross(c - a);
    const Vec3f centroid = (a + b + c) / 3.f;
    if (n.norm() > 0 && n.normalized().z() > 0.5f &&
        centroid.z() > static_cast<float>(head_joint_in_world.z())) {
      face_faces->push_back(f);
    }
  }
}

}  // namespace vbc
