// A built-in library of procedural basic motions for the studio's database (issue 3 §3; Xu et
// al. 2011 §4 record the actor performing walks, runs, jumps, kicks, punches, waves and twists,
// each in several directions). The embedded default has only three Debian BVH clips, so these
// motions are generated in code.
//
// Every motion is played by a hard-coded 31-joint cmu_mb skeleton (joint_names.h) in CMU BVH
// units (1 unit = 0.0564 m, ~31 units tall) with identity rest rotations and a T-pose rest, like
// the cgspeed clips: +Y up, facing +Z, left = +X, feet on y = 0 at rest (root at its rest
// offset). RetargetMotion therefore maps them onto any actor exactly as it maps a BVH clip.
//
// How they are made: the pelvis follows a designed trajectory; feet are placed on the floor and
// held still during stance (heel and toe rockers), swing feet follow smooth arcs, and the legs
// reach them by two-bone IK (knees toward the feet's forward direction); spine, head and arms
// follow joint-angle curves (periodic sums of cosines or Catmull-Rom keyframes) or hand targets
// (punches). The locomotion root speed is the footprint spacing over the cycle time, so stance
// feet do not slide. Locomotion paths are centred on the origin (the clip's middle frame passes
// through it), stationary motions stand at the origin.
//
//   walk             1.3 m/s, 1.06 s cycle, heel strike and toe-off, counter arm swing
//   run              3.0 m/s, 0.70 s cycle, flight phases, arms bent ~90 degrees
//   hop              hops on the right foot, left leg bent back, arms out for balance
//   jump             two-foot jump: crouch, arm swing, takeoff, ballistic flight, landing
//   kick             right front kick: chamber, extension, re-chamber, guard stance
//   punch            right straight punches from a guard stance, torso rotating into them
//   punch_both       both fists forward at once
//   punch_updown     right fist punches up overhead, then down low in front
//   punch_leftright  right fist punches to the right, left fist to the left
//   wave             right arm raised, forearm waving side to side, then lowered
//   twist            torso twisting left and right, feet planted, arms swinging along
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vbc/motion/motion.h"

namespace vbc {

// The names MakeBasicMotion accepts, in the order above.
std::vector<std::string> BasicMotionNames();
bool IsBasicMotionName(const std::string& name);

struct BasicMotionOptions {
  // Frames per second of the clip, in (0, 1000].
  double fps = 45;
  // Seconds from the first to the last frame; 0 = the motion's natural length (two or more
  // cycles or repetitions); otherwise in (0, 3600]. Longer clips repeat the cycle.
  double duration_s = 0;
  // The whole performance turned about +Y through the origin, degrees (0 faces +Z, 90 faces +X).
  double facing_deg = 0;
  // 0 = the nominal motion; any other seed jitters amplitudes, timings and phases a little
  // (deterministically: the same seed gives the same clip).
  uint32_t seed = 0;
  // Relative size of the seeded jitter (1 sigma), in [0, 0.3].
  double variation = 0.05;
  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// The named motion on the built-in cmu_mb skeleton: format "builtin", source "builtin:<name>",
// unit_hint_m 0.0564, end sites set. Throws InputError listing the known names for an unknown
// name, and for bad options.
Motion MakeBasicMotion(const std::string& name, const BasicMotionOptions& options);

// The built-in skeleton (T-pose, CMU units) and its end sites (Motion::end_sites layout).
Skeleton BasicMotionSkeleton();
std::vector<Vec3d> BasicMotionEndSites();

// The whole performance turned by `facing_deg` about +Y through the origin: root translations
// and root rotations (world-space turn, so every frame turns alike). Used for `--directions N`
// (0/90/180/270 for 4, 0/180 for 2).
Motion RotateMotion(const Motion& motion, double facing_deg);

// Expands `--motion` arguments: "builtin:all" becomes every basic motion name, "builtin:<name>"
// becomes <name>, anything else is a file path and is returned as it is (a file literally named
// like a basic motion needs a directory: "./walk"). Order is kept. Throws InputError listing the
// names for an unknown "builtin:" name.
std::vector<std::string> ExpandMotionSpecs(const std::vector<std::string>& specs);

}  // namespace vbc
