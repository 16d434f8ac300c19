// Joint-naming conventions and the name tables that map them onto one hub naming.
//
// The hub is the 31-joint `cmu_mb` naming (MotionBuilder-style CMU: Hips, LHipJoint, LeftUpLeg,
// LeftLeg, LeftFoot, LeftToeBase, LowerBack, Spine, Spine1, Neck, Neck1, Head, LeftShoulder
// (clavicle), LeftArm, LeftForeArm, LeftHand, LeftFingerBase, LeftHandIndex1, LThumb, ...).
// Every known convention maps each of its joints to a hub name, or to "" (joint known, no hub
// counterpart: it is ignored by retargeting). Canonical joints and retargeting go through the hub.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace vbc {

struct JointConvention {
  std::string name;         // e.g. "cmu_mb", "cmu_3dsmax", "cmu_19j", "boxing_toes"
  std::string description;  // one line for --help and info output
  // joint name in this convention -> hub name ("" = known, no counterpart)
  std::map<std::string, std::string> to_hub;
};

// All built-in conventions.
const std::vector<JointConvention>& KnownJointConventions();

// A convention by name; throws InputError listing the known ones.
const JointConvention& JointConventionByName(const std::string& name);

// The hub names of the 31-joint cmu_mb skeleton.
const std::vector<std::string>& HubJointNames();

// The convention that knows every one of `joint_names` and has the most names in common with
// them; nullopt when none knows them all.
std::optional<std::string> DetectJointConvention(const std::vector<std::string>& joint_names);

// Maps joint names onto hub names. `explicit_map` (name -> hub name, "" to ignore) wins over the
// detected convention. Throws InputError listing every joint that no table and no explicit entry
// knows, with `source` (the file) named.
std::map<std::string, std::string> MapJointsToHub(
    const std::vector<std::string>& joint_names,
    const std::map<std::string, std::string>& explicit_map, const std::string& source,
    std::string* convention_used = nullptr);

}  // namespace vbc
