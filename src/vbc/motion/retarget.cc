#include "vbc/motion/retarget.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "vbc/body/body_parts.h"
#include "vbc/body/joint_names.h"
#include "vbc/geometry/rotation.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"
#include "vbc/util/timer.h"

namespace vbc {

void RetargetOptions::Check() const {
  if (!(fixed_scale >= 0) || !std::isfinite(fixed_scale)) {
    VBC_THROW_INPUT("RetargetOptions.fixed_scale = {}: must be 0 (unit hint) or > 0", fixed_scale);
  }
  if (!(min_direction_fraction > 0 && min_direction_fraction < 1)) {
    VBC_THROW_INPUT("RetargetOptions.min_direction_fraction = {}: must be in (0, 1)",
                    min_direction_fraction);
  }
}

nlohmann::json RetargetSummary::ToJson() const {
  nlohmann::json j;
  j["source_convention"] = source_convention;
  j["actor_convention"] = actor_convention;
  nlohmann::json m = nlohmann::json::array();
  for (const auto& [a, s] : mapped) m.push_back({{"actor", a}, {"source", s}});
  j["mapped"] = m;
  j["ignored_source_joints"] = ignored_source_joints;
  j["unmapped_actor_joints"] = unmapped_actor_joints;
  j["source_leg_length"] = source_leg_length;
  j["actor_leg_length"] = actor_leg_length;
  j["scale"] = scale;
  j["floor_offset"] = floor_offset;
  j["frames"] = frames;
  j["time_ms"] = time_ms;
  return j;
}

std::string RetargetSummary::ToText() const {
  std::string s = fmt::format("retarget: {} frames, source convention {}, actor convention {}\n",
                              frames, source_convention, actor_convention);
  s += fmt::format("  {} joints mapped; leg length source {:.4g} -> actor {:.4g}, scale {:.4g}, "
                   "floor offset {:.4f}\n",
                   mapped.size(), source_leg_length, actor_leg_length, scale, floor_offset);
  if (!ignored_source_joints.empty()) s += "  ignored source joints: " + JoinNames(ignored_source_joints) + "\n";
  if (!unmapped_actor_joints.empty()) {
    s += "  actor joints following their parent: " + JoinNames(unmapped_actor_joints) + "\n";
  }
  s += fmt::format("  {:.1f} ms\n", time_ms);
  return s;
}

namespace {

// Hub name -> joint index; InputError when two joints claim one hub joint.
std::map<std::string, int> HubToJoint(const Skeleton& skeleton,
                                      const std::map<std::string, std::string>& to_hub,
                                      const std::string& source) {
  std::map<std::string, int> hub_to_joint;
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    auto it = to_hub.find(skeleton.joint_names[j]);
    if (it == to_hub.end() || it->second.empty()) continue;
    auto [pos, inserted] = hub_to_joint.emplace(it->second, j);
    if (!inserted) {
      throw InputError(source, "", fmt::format("joints '{}' and '{}' both map to hub joint '{}'; "
                                               "map one of them to \"\" in the joint map",
                                               skeleton.joint_names[pos->second],
                                               skeleton.joint_names[j], it->second));
    }
  }
  return hub_to_joint;
}

void RequireCanonical(const std::map<std::string, int>& hub_to_joint, const std::string& source,
                      const std::string& what) {
  std::vector<std::string> missing;
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const auto joint = static_cast<CanonicalJoint>(c);
    if (!hub_to_joint.count(CanonicalJointHubName(joint))) {
      missing.push_back(fmt::format("{} ({})", CanonicalJointHubName(joint), CanonicalJointName(joint)));
    }
  }
  if (!missing.empty()) {
    throw InputError(source, "", fmt::format("the {} lacks joint(s) needed for retargeting: {} "
                                             "(map them with a joint map)", what, JoinNames(missing)));
  }
}

// Average hip-knee-ankle chain length of both legs in a rest pose.
double LegLength(const std::vector<Vec3d>& rest, const std::map<std::string, int>& hub) {
  double sum = 0;
  for (const char* side : {"Left", "Right"}) {
    const Vec3d& hip = rest[hub.at(std::string(side) + "UpLeg")];
    const Vec3d& knee = rest[hub.at(std::string(side) + "Leg")];
    const Vec3d& ankle = rest[hub.at(std::string(side) + "Foot")];
    sum += (knee - hip).norm() + (ankle - knee).norm();
  }
  return 0.5 * sum;
}

// Links whose rest direction is the rig's convention, not the body's: the clavicles and the
// pelvis-to-hip links of CMU-style skeletons.
bool IsRigLinkHubName(const std::string& hub) {
  return hub == "LeftShoulder" || hub == "RightShoulder" || hub == "LHipJoint" || hub == "RHipJoint";
}

bool IsDescendant(const Skeleton& s, int joint, int ancestor) {
  for (int p = s.parents[joint]; p >= 0; p = s.parents[p]) {
    if (p == ancestor) return true;
  }
  return false;
}

}  // namespace

Motion RetargetMotion(const RetargetOptions& options, const Motion& source, const Actor& actor,
                      RetargetSummary* summary) {
  Timer timer;
  options.Check();
  ValidateMotion(source);
  const Skeleton& ss = source.skeleton;
  const Skeleton& ts = actor.skeleton;
  ts.Validate();
  const std::string actor_source = actor.name.empty() ? "actor" : "actor '" + actor.name + "'";

  // --- 1. Hub mapping on both sides.
  RetargetSummary sum;
  const auto source_to_hub = MapJointsToHub(ss.joint_names, options.joint_map, source.source,
                                            &sum.source_convention);
  const auto actor_to_hub = MapJointsToHub(ts.joint_names, options.actor_joint_map, actor_source,
                                           &sum.actor_convention);
  const auto source_hub = HubToJoint(ss, source_to_hub, source.source);
  const auto actor_hub = HubToJoint(ts, actor_to_hub, actor_source);
  RequireCanonical(source_hub, source.source, "motion");
  RequireCanonical(actor_hub, actor_source, "actor");

  const int nt = ts.num_joints();
  std::vector<int> src_of(nt, -1);  // actor joint -> source joint
  for (int j = 0; j < nt; ++j) {
    auto it = actor_to_hub.find(ts.joint_names[j]);
    if (it == actor_to_hub.end() || it->second.empty()) continue;
    if (auto s = source_hub.find(it->second); s != source_hub.end()) src_of[j] = s->second;
  }
  {
    std::vector<bool> used(ss.num_joints(), false);
    for (int j = 0; j < nt; ++j) {
      if (src_of[j] >= 0) {
        used[src_of[j]] = true;
        sum.mapped.emplace_back(ts.joint_names[j], ss.joint_names[src_of[j]]);
      } else {
        sum.unmapped_actor_joints.push_back(ts.joint_names[j]);
      }
    }
    for (int s = 0; s < ss.num_joints(); ++s) {
      if (!used[s]) sum.ignored_source_joints.push_back(ss.joint_names[s]);
    }
  }

  // --- 2. Rest poses and alignment rotations.
  const std::vector<Rigid3d> src_rest = RestWorldFromJoint(ss);
  const std::vector<Rigid3d> act_rest = RestWorldFromJoint(ts);
  const std::vector<Vec3d> src_rest_p = JointPositions(src_rest);
  const std::vector<Vec3d> act_rest_p = JointPositions(act_rest);
  std::vector<Quatd> src_rest_r(ss.num_joints()), act_rest_r(nt);
  for (int s = 0; s < ss.num_joints(); ++s) src_rest_r[s] = Quatd(src_rest[s].linear()).normalized();
  for (int j = 0; j < nt; ++j) act_rest_r[j] = Quatd(act_rest[j].linear()).normalized();
  sum.source_leg_length = LegLength(src_rest_p, source_hub);
  sum.actor_leg_length = LegLength(act_rest_p, actor_hub);
  if (!(sum.source_leg_length > 0)) throw InputError(source.source, "", "the motion's rest legs have zero length");
  if (!(sum.actor_leg_length > 0)) throw InputError(actor_source, "", "the actor's rest legs have zero length");
  const double src_eps = options.min_direction_fraction * sum.source_leg_length;
  const double act_eps = options.min_direction_fraction * sum.actor_leg_length;

  const std::vector<std::vector<int>> act_children = ts.Children();
  std::vector<Quatd> align(nt, Quatd::Identity());
  std::vector<bool> has_align(nt, false);
  for (int j = 0; j < nt; ++j) {
    const int s = src_of[j];
    if (s < 0) continue;
    std::vector<Vec3d> from, to;
    // The first mapped, non-degenerate descendant of each child branch.
    auto frontier = [&](auto&& self, int k) -> void {
      const int sk = src_of[k];
      if (sk >= 0) {
        if (!IsDescendant(ss, sk, s)) return;  // inconsistent hierarchies: no information
        const Vec3d a = act_rest_p[k] - act_rest_p[j];
        const Vec3d b = src_rest_p[sk] - src_rest_p[s];
        if (a.norm() > act_eps && b.norm() > src_eps) {
          from.push_back(a.normalized());
          to.push_back(b.normalized());
          return;
        }
      }
      for (int c : act_children[k]) self(self, c);
    };
    for (int c : act_children[j]) frontier(frontier, c);
    if (!from.empty()) {
      align[j] = BestRotation(from, to);
      has_align[j] = true;
    }
  }
  // Clavicles and hip links keep their rest direction relative to the trunk: where a rig roots
  // its clavicle (at the chest joint, steeply up and out, as CMU and the built-in skeleton do, or
  // beside the neck, level) or how its pelvis reaches the hips is the rig's convention, not the
  // body's, and aligning the bone's direction would move the other rig's shoulders or hips by the
  // difference (the sample actor's shoulders by 14 cm, to the ears, from the built-in motions).
  // The limbs' own alignment still turns the upper arms and thighs.
  for (int j = 0; j < nt; ++j) {
    auto hub = actor_to_hub.find(ts.joint_names[j]);
    if (hub == actor_to_hub.end() || !IsRigLinkHubName(hub->second)) continue;
    has_align[j] = false;
    align[j] = Quatd::Identity();
  }
  // Mapped joints without mapped descendants (and the rig links) inherit from the nearest
  // aligned ancestor.
  for (int j = 0; j < nt; ++j) {
    if (src_of[j] < 0 || has_align[j]) continue;
    for (int p = ts.parents[j]; p >= 0; p = ts.parents[p]) {
      if (has_align[p]) {
        align[j] = align[p];
        break;
      }
    }
  }

  // --- 3./4. Per frame: world rotations, Hips placement.
  const double scale = options.scale_by_leg_length
                           ? sum.actor_leg_length / sum.source_leg_length
                           : (options.fixed_scale > 0 ? options.fixed_scale
                                                      : (source.unit_hint_m > 0 ? source.unit_hint_m : 1.0));
  sum.scale = scale;
  const int src_hips = source_hub.at("Hips");
  const int act_hips = actor_hub.at("Hips");
  std::vector<int> feet;
  for (const char* hub : {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"}) {
    if (auto it = actor_hub.find(hub); it != actor_hub.end()) feet.push_back(it->second);
  }
  const Vec3d rest_root = ts.rest_offsets[0];

  Motion out;
  out.source = source.source;
  out.format = "retargeted";
  out.skeleton = ts;
  out.fps = source.fps;
  out.unit_hint_m = 1.0;
  out.up_axis = "Y";
  out.notes = source.notes;
  const int num_frames = source.num_frames();
  out.frames.resize(num_frames);
  std::vector<double> lowest_foot(num_frames, 0.0);  // min over feet of height above rest height
  ParallelFor(num_frames, [&](int64_t f) {
    const std::vector<Rigid3d> src_world = ForwardKinematics(ss, source.frames[f]);
    std::vector<Quatd> world(nt);
    for (int j = 0; j < nt; ++j) {
      const int s = src_of[j];
      if (s >= 0) {
        const Quatd delta = Quatd(src_world[s].linear()) * src_rest_r[s].inverse();
        world[j] = (delta * align[j] * act_rest_r[j]).normalized();
      } else {
        world[j] = j == 0 ? act_rest_r[0] : (world[ts.parents[j]] * ts.rest_rotations[j]).normalized();
      }
    }
    Pose pose = PoseFromWorldRotations(ts, world, rest_root);
    // Hips position: the root translation moves every joint rigidly.
    std::vector<Rigid3d> act_world = ForwardKinematics(ts, pose);
    const Vec3d hips_target = scale * src_world[src_hips].translation();
    const Vec3d shift = hips_target - act_world[act_hips].translation();
    pose.root_translation += shift;
    double lowest = 1e300;
    for (int k : feet) lowest = std::min(lowest, act_world[k].translation().y() + shift.y() - act_rest_p[k].y());
    lowest_foot[f] = feet.empty() ? 0.0 : lowest;
    out.frames[f] = std::move(pose);
  }, 8);

  // One vertical offset for the clip: the lowest foot joint touches its rest height.
  sum.floor_offset = 0;
  if (options.place_on_floor && num_frames > 0 && !feet.empty()) {
    sum.floor_offset = -*std::min_element(lowest_foot.begin(), lowest_foot.end());
    for (Pose& pose : out.frames) pose.root_translation.y() += sum.floor_offset;
  }
  sum.frames = num_frames;
  sum.time_ms = timer.ElapsedMs();
  if (summary) *summary = std::move(sum);
  return out;
}

}  // namespace vbc
