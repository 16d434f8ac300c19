// Retargeting a motion onto an actor's skeleton (DESIGN: database motions and queries are played
// by the actor; Xu et al. 2011 §4 drive the actor with captured motion).
//
// Method (bone-direction transfer through the hub naming of joint_names.h):
//  1. Source and actor joints are mapped onto hub names (MapJointsToHub; explicit joint maps win).
//     The hub joints behind the 16 canonical joints must exist on both sides.
//  2. Rest poses: the source's zero-rotation pose (a T-pose for CMU) and the actor's rest pose
//     (an A-pose). For every mapped actor joint j (source joint s) an alignment rotation A_j
//     rotates the actor's rest directions from j to its first mapped descendant in each child
//     branch onto the source's rest directions between the corresponding joints (Kabsch,
//     BestRotation); zero-length directions are skipped in favour of deeper descendants. Joints
//     without mapped descendants inherit A of their nearest mapped ancestor, and so do the
//     clavicles and hip links (hub LeftShoulder, RightShoulder, LHipJoint, RHipJoint): their
//     rest direction is a rig convention (a clavicle rooted at the chest joint and steep, or
//     beside the neck and level), so they move from their own rest as the source's move from
//     theirs, and the shoulders and hips stay where the actor's rest has them relative to the
//     trunk instead of moving by the rigs' difference.
//  3. Per frame: D_s = Rs_world(t) * Rs_rest_world^-1 and the actor's joint world rotation is
//     D_s * A_j * Rt_rest_world(j). Unmapped actor joints follow their parent rigidly (rest local
//     rotation). Joint rotations only: the actor's bone lengths never change.
//  4. Root: the actor's Hips follow the source Hips scaled by actor leg length / source leg
//     length (hip-knee-ankle, both legs averaged). Then one vertical offset for the whole clip
//     puts the feet on the floor: over all frames and all foot/toe joints (hub LeftFoot,
//     RightFoot, LeftToeBase, RightToeBase), the smallest height above that joint's own rest
//     height is zero, i.e. the lowest foot joint touches its rest height and no foot joint ever
//     goes below it (the actor's rest feet stand on y = 0). No per-frame ground contact.
// Both motions are +Y up (the importer converts); the result is in the actor's units (metres).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/actor.h"
#include "vbc/motion/motion.h"

namespace vbc {

struct RetargetOptions {
  // Source joint name -> hub name ("" = ignore); wins over the detected naming convention.
  std::map<std::string, std::string> joint_map;
  // The same for the actor's joints.
  std::map<std::string, std::string> actor_joint_map;
  // Scale the root translation by actor leg length / source leg length.
  bool scale_by_leg_length = true;
  // Actor units per source unit when scale_by_leg_length is false; 0 = the motion's unit_hint_m
  // (1 when unknown); otherwise > 0.
  double fixed_scale = 0.0;
  // Shift the clip vertically so the feet rest on the floor (see the header comment).
  bool place_on_floor = true;
  // Directions shorter than this fraction of the leg length count as zero-length when aligning
  // rest poses; in (0, 1).
  double min_direction_fraction = 1e-3;
  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

struct RetargetSummary {
  std::string source_convention;  // convention used for the source names ("explicit" if none)
  std::string actor_convention;
  std::vector<std::pair<std::string, std::string>> mapped;  // (actor joint, source joint)
  std::vector<std::string> ignored_source_joints;  // mapped to "" or without actor counterpart
  std::vector<std::string> unmapped_actor_joints;  // follow their parent rigidly
  double source_leg_length = 0;  // source units
  double actor_leg_length = 0;   // actor units
  double scale = 1;              // actor units per source unit for the root translation
  double floor_offset = 0;       // vertical shift applied to the whole clip, actor units
  int frames = 0;
  double time_ms = 0;

  nlohmann::json ToJson() const;
  std::string ToText() const;
};

// The source motion played on the actor's skeleton (same frames and fps). `summary` may be null.
Motion RetargetMotion(const RetargetOptions& options, const Motion& source, const Actor& actor,
                      RetargetSummary* summary = nullptr);

}  // namespace vbc
