#include "vbc/body/joint_names.h"

#include <algorithm>
#include <set>

#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

// Mirrors a table of left-side entries onto the right ("Left" -> "Right", "L" -> "R" prefixes).
void AddMirrored(std::map<std::string, std::string>* table,
                 const std::vector<std::pair<std::string, std::string>>& left) {
  auto mirror = [](const std::string& s) {
    if (s.rfind("Left", 0) == 0) return "Right" + s.substr(4);
    if (s.rfind("left", 0) == 0) return "right" + s.substr(4);
    if (s.rfind("L", 0) == 0) return "R" + s.substr(1);
    if (s.rfind("l", 0) == 0) return "r" + s.substr(1);
    return s;
  };
  for (const auto& [name, hub] : left) {
    (*table)[name] = hub;
    (*table)[mirror(name)] = hub.empty() ? "" : mirror(hub);
  }
}

std::vector<JointConvention> BuildConventions() {
  std::vector<JointConvention> conventions;
  {
    JointConvention c{"cmu_mb", "CMU MotionBuilder-style 31 joints (cgspeed MB, shared actors)", {}};
    c.to_hub = {{"Hips", "Hips"},     {"LowerBack", "LowerBack"}, {"Spine", "Spine"},
                {"Spine1", "Spine1"}, {"Neck", "Neck"},           {"Neck1", "Neck1"},
                {"Head", "Head"}};
    AddMirrored(&c.to_hub, {{"LHipJoint", "LHipJoint"},
                            {"LeftUpLeg", "LeftUpLeg"},
                            {"LeftLeg", "LeftLeg"},
                            {"LeftFoot", "LeftFoot"},
                            {"LeftToeBase", "LeftToeBase"},
                            {"LeftShoulder", "LeftShoulder"},
                            {"LeftArm", "LeftArm"},
                            {"LeftForeArm", "LeftForeArm"},
                            {"LeftHand", "LeftHand"},
                            {"LeftFingerBase", "LeftFingerBase"},
                            {"LeftHandIndex1", "LeftHandIndex1"},
                            {"LeftHandFinger1", "LeftHandIndex1"},  // actors' spelling
                            {"LFingers", "LeftHandIndex1"},  // older cgspeed release (Debian's 01_01.bvh)
                            {"LThumb", "LThumb"}});
    conventions.push_back(std::move(c));
  }
  {
    JointConvention c{"cmu_3dsmax", "CMU 3ds Max-style 31 joints (cgspeed Max: LeftHip, LeftKnee, ...)", {}};
    c.to_hub = {{"Hips", "Hips"},   {"lowerback", "LowerBack"}, {"Chest", "Spine"},
                {"Chest2", "Spine1"}, {"lowerneck", "Neck"},    {"Neck", "Neck1"},
                {"Head", "Head"}};
    AddMirrored(&c.to_hub, {{"LHipJoint", "LHipJoint"},
                            {"LeftHip", "LeftUpLeg"},
                            {"LeftKnee", "LeftLeg"},
                            {"LeftAnkle", "LeftFoot"},
                            {"LeftToe", "LeftToeBase"},
                            {"LeftCollar", "LeftShoulder"},
                            {"LeftShoulder", "LeftArm"},
                            {"LeftElbow", "LeftForeArm"},
                            {"LeftWrist", "LeftHand"},
                            {"lhand", "LeftFingerBase"},
                            {"LFingers", "LeftHandIndex1"},
                            {"LThumb", "LThumb"}});
    conventions.push_back(std::move(c));
  }
  {
    JointConvention c{"cmu_19j", "simplified 19-joint CMU skeleton (LeftHip/LeftKnee/..., CS_BVH)", {}};
    c.to_hub = {{"Hips", "Hips"}, {"Chest", "Spine"}, {"CS_BVH", "Spine1"}, {"Neck", "Neck"},
                {"Head", "Head"}};
    AddMirrored(&c.to_hub, {{"LeftHip", "LeftUpLeg"},
                            {"LeftKnee", "LeftLeg"},
                            {"LeftAnkle", "LeftFoot"},
                            {"LeftCollar", "LeftShoulder"},
                            {"LeftShoulder", "LeftArm"},
                            {"LeftElbow", "LeftForeArm"},
                            {"LeftWrist", "LeftHand"}});
    conventions.push_back(std::move(c));
  }
  {
    JointConvention c{"boxing_toes", "Boxing_Toes.bvh 21 joints (Hips, Ab, Chest, LeftCollar, ...)", {}};
    c.to_hub = {{"Hips", "Hips"}, {"Ab", "Spine"}, {"Chest", "Spine1"}, {"Neck", "Neck"},
                {"Head", "Head"}};
    AddMirrored(&c.to_hub, {{"LeftHip", "LeftUpLeg"},
                            {"LeftKnee", "LeftLeg"},
                            {"LeftAnkle", "LeftFoot"},
                            {"LeftToes", "LeftToeBase"},
                            {"LeftCollar", "LeftShoulder"},
                            {"LeftShoulder", "LeftArm"},
                            {"LeftElbow", "LeftForeArm"},
                            {"LeftWrist", "LeftHand"}});
    conventions.push_back(std::move(c));
  }
  return conventions;
}

// Assimp names BVH end sites "<joint>_EndSite"-like; FBX adds "_$AssimpFbx$_" helpers. Both are
// structural, never real joints.
bool IsStructuralName(const std::string& name) {
  return name.find("EndSite") != std::string::npos || name.find("End Site") != std::string::npos ||
         name.find("$AssimpFbx$") != std::string::npos;
}

}  // namespace

const std::vector<JointConvention>& KnownJointConventions() {
  static const std::vector<JointConvention> conventions = BuildConventions();
  return conventions;
}

const JointConvention& JointConventionByName(const std::string& name) {
  std::vector<std::string> names;
  for (const JointConvention& c : KnownJointConventions()) {
    if (c.name == name) return c;
    names.push_back(c.name);
  }
  VBC_THROW_INPUT("unknown joint convention '{}' (known: {})", name, JoinNames(names));
}

const std::vector<std::string>& HubJointNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& [name, hub] : KnownJointConventions()[0].to_hub) {
      if (name == hub) n.push_back(hub);
    }
    return n;
  }();
  return names;
}

std::optional<std::string> DetectJointConvention(const std::vector<std::string>& joint_names) {
  std::optional<std::string> best;
  size_t best_hits = 0;
  for (const JointConvention& c : KnownJointConventions()) {
    size_t hits = 0;
    bool all = true;
    for (const std::string& n : joint_names) {
      if (IsStructuralName(n)) continue;
      if (c.to_hub.count(n)) ++hits;
      else all = false;
    }
    if (all && hits > best_hits) {
      best = c.name;
      best_hits = hits;
    }
  }
  return best;
}

std::map<std::string, std::string> MapJointsToHub(
    const std::vector<std::string>& joint_names,
    const std::map<std::string, std::string>& explicit_map, const std::string& source,
    std::string* convention_used) {
  // The convention: the one that knows all joints not mapped explicitly, else the one that knows
  // the most (so the error lists the fewest unknown names).
  std::vector<std::string> rest;
  for (const std::string& n : joint_names) {
    if (!explicit_map.count(n) && !IsStructuralName(n)) rest.push_back(n);
  }
  const JointConvention* convention = nullptr;
  size_t best_hits = 0;
  for (const JointConvention& c : KnownJointConventions()) {
    size_t hits = 0;
    for (const std::string& n : rest) hits += c.to_hub.count(n);
    if (hits > best_hits || (hits == best_hits && convention == nullptr && hits > 0)) {
      best_hits = hits;
      convention = &c;
    }
  }
  std::map<std::string, std::string> to_hub;
  std::vector<std::string> unknown;
  const std::set<std::string> hub(HubJointNames().begin(), HubJointNames().end());
  for (const std::string& n : joint_names) {
    if (IsStructuralName(n)) continue;
    if (auto it = explicit_map.find(n); it != explicit_map.end()) {
      if (!it->second.empty() && !hub.count(it->second)) {
        throw InputError(source, "joint map entry '" + n + "'",
                         "'" + it->second + "' is not a hub joint name (expected one of: " +
                             JoinNames(HubJointNames()) + ", or \"\" to ignore)");
      }
      to_hub[n] = it->second;
    } else if (convention != nullptr && convention->to_hub.count(n)) {
      to_hub[n] = convention->to_hub.at(n);
    } else {
      unknown.push_back(n);
    }
  }
  if (!unknown.empty()) {
    throw InputError(source, "",
                     fmt::format("{} unknown joint name(s): {} (closest known convention: {}; map "
                                 "them explicitly with --joint-map, \"\" to ignore)",
                                 unknown.size(), JoinNames(unknown),
                                 convention ? convention->name : "none"));
  }
  if (convention_used) *convention_used = convention ? convention->name : "explicit";
  return to_hub;
}

}  // namespace vbc
