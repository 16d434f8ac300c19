#include "vbc/motion/motion.h"

#include <fmt/format.h>

#include <algorithm>

#include "vbc/body/joint_names.h"
#include "vbc/util/exception.h"

namespace vbc {

std::vector<Rigid3d> WorldFromJointAtFrame(const Motion& motion, int frame) {
  VBC_CHECK_GE(frame, 0);
  VBC_CHECK_LT(frame, motion.num_frames());
  return ForwardKinematics(motion.skeleton, motion.frames[frame]);
}

std::vector<Vec3d> JointPositionsAtFrame(const Motion& motion, int frame) {
  return JointPositions(WorldFromJointAtFrame(motion, frame));
}

void ValidateMotion(const Motion& motion) {
  motion.skeleton.Validate();
  VBC_CHECK(motion.fps > 0);
  const size_t n = motion.skeleton.joint_names.size();
  VBC_CHECK(motion.end_sites.empty() || motion.end_sites.size() == n);
  for (const Pose& pose : motion.frames) VBC_CHECK_EQ(pose.rotations.size(), n);
}

namespace {

// Vertical extent of the rest pose (joints and end sites), file units.
double RestHeight(const Motion& motion) {
  const std::vector<Rigid3d> rest = RestWorldFromJoint(motion.skeleton);
  double lo = 1e300, hi = -1e300;
  for (size_t j = 0; j < rest.size(); ++j) {
    Vec3d p = rest[j].translation();
    lo = std::min(lo, p.y());
    hi = std::max(hi, p.y());
    if (!motion.end_sites.empty() && !motion.end_sites[j].isZero()) {
      p = rest[j] * motion.end_sites[j];
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
  }
  return rest.empty() ? 0.0 : hi - lo;
}

}  // namespace

nlohmann::json MotionInfoJson(const Motion& motion) {
  nlohmann::json j;
  j["source"] = motion.source;
  j["format"] = motion.format;
  j["fps"] = motion.fps;
  j["frames"] = motion.num_frames();
  j["duration_s"] = motion.duration_s();
  j["unit_hint_m"] = motion.unit_hint_m;
  j["up_axis"] = motion.up_axis;
  j["convention"] = DetectJointConvention(motion.skeleton.joint_names).value_or("");
  j["rest_height_units"] = RestHeight(motion);
  nlohmann::json joints = nlohmann::json::array();
  const Skeleton& s = motion.skeleton;
  for (int k = 0; k < s.num_joints(); ++k) {
    const Vec3d& o = s.rest_offsets[k];
    joints.push_back({{"name", s.joint_names[k]},
                      {"parent", s.parents[k] < 0 ? "" : s.joint_names[s.parents[k]]},
                      {"offset", {o.x(), o.y(), o.z()}}});
  }
  j["joints"] = joints;
  j["notes"] = motion.notes;
  return j;
}

std::string MotionInfoText(const Motion& motion) {
  const std::string convention =
      DetectJointConvention(motion.skeleton.joint_names).value_or("none (use a joint map)");
  std::string s = fmt::format("{} ({})\n", motion.source, motion.format.empty() ? "?" : motion.format);
  s += fmt::format("  {} frames at {:g} fps, {:.2f} s\n", motion.num_frames(), motion.fps,
                   motion.duration_s());
  s += fmt::format("  {} joints, convention {}\n", motion.skeleton.num_joints(), convention);
  s += fmt::format("  rest height {:.3f} units", RestHeight(motion));
  if (motion.unit_hint_m > 0) {
    s += fmt::format(" (~{:.2f} m at {:g} m/unit)", RestHeight(motion) * motion.unit_hint_m,
                     motion.unit_hint_m);
  }
  s += fmt::format(", file up axis {}\n", motion.up_axis);
  for (const std::string& note : motion.notes) s += "  note: " + note + "\n";
  return s;
}

}  // namespace vbc
