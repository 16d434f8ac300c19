#include "vbc/motion/basic_motions.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "vbc/motion/basic_motions_rig.h"
#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

using namespace basic_motions;

constexpr const char* kBuiltinPrefix = "builtin:";

// FNV-1a of the name: the same seed jitters different motions differently.
uint32_t NameSalt(const std::string& name) {
  uint32_t h = 2166136261u;
  for (unsigned char ch : name) h = (h ^ ch) * 16777619u;
  return h;
}

Clip ClipByName(const std::string& name, Jitter* jitter) {
  if (name == "walk") return WalkClip(jitter);
  if (name == "run") return RunClip(jitter);
  if (name == "hop") return HopClip(jitter);
  if (name == "jump") return JumpClip(jitter);
  if (name == "kick") return KickClip(jitter);
  if (name == "punch") return PunchClip(PunchKind::kOneHand, jitter);
  if (name == "punch_both") return PunchClip(PunchKind::kBothHands, jitter);
  if (name == "punch_updown") return PunchClip(PunchKind::kUpDown, jitter);
  if (name == "punch_leftright") return PunchClip(PunchKind::kLeftRight, jitter);
  if (name == "wave") return WaveClip(jitter);
  if (name == "twist") return TwistClip(jitter);
  throw InputError("builtin:" + name, "",
                   "unknown basic motion '" + name + "' (expected one of: " + JoinNames(BasicMotionNames()) +
                       ", or builtin:all)");
}

}  // namespace

std::vector<std::string> BasicMotionNames() {
  return {"walk", "run", "hop", "jump", "kick", "punch", "punch_both", "punch_updown", "punch_leftright",
          "wave", "twist"};
}

bool IsBasicMotionName(const std::string& name) {
  const std::vector<std::string> names = BasicMotionNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

void BasicMotionOptions::Check() const {
  if (!(fps > 0 && fps <= 1000)) VBC_THROW_INPUT("BasicMotionOptions.fps = {}: must be in (0, 1000]", fps);
  if (!(duration_s == 0 || (duration_s > 0 && duration_s <= 3600))) {
    VBC_THROW_INPUT("BasicMotionOptions.duration_s = {}: must be 0 (natural length) or in (0, 3600]", duration_s);
  }
  if (!std::isfinite(facing_deg)) VBC_THROW_INPUT("BasicMotionOptions.facing_deg = {}: must be finite", facing_deg);
  if (!(variation >= 0 && variation <= 0.3)) {
    VBC_THROW_INPUT("BasicMotionOptions.variation = {}: must be in [0, 0.3]", variation);
  }
}

Skeleton BasicMotionSkeleton() {
  Skeleton s = SkeletonM();
  for (Vec3d& o : s.rest_offsets) o /= kUnitM;
  return s;
}

std::vector<Vec3d> BasicMotionEndSites() {
  std::vector<Vec3d> e = EndSitesM();
  for (Vec3d& o : e) o /= kUnitM;
  return e;
}

Motion MakeBasicMotion(const std::string& name, const BasicMotionOptions& options) {
  options.Check();
  Jitter jitter(options.seed, NameSalt(name), options.variation);
  const Clip clip = ClipByName(name, &jitter);

  const double duration = options.duration_s > 0 ? options.duration_s : clip.period_s * clip.natural_cycles;
  const int num_frames = static_cast<int>(std::floor(duration * options.fps + 1e-6)) + 1;

  Motion m;
  m.source = kBuiltinPrefix + name;
  m.format = "builtin";
  m.skeleton = BasicMotionSkeleton();
  m.end_sites = BasicMotionEndSites();
  m.fps = options.fps;
  m.unit_hint_m = kUnitM;
  m.up_axis = "Y";
  m.frames.reserve(num_frames);
  double shortfall = 0;
  for (int i = 0; i < num_frames; ++i) {
    PoseBuilder b;
    clip.pose_at(i / options.fps, &b);
    Pose p = b.pose();
    p.root_translation /= kUnitM;
    m.frames.push_back(std::move(p));
    shortfall = std::max(shortfall, b.max_shortfall());
  }
  // Locomotion: centre the path on the origin (horizontally).
  if (clip.travels) {
    Vec3d mid = 0.5 * (m.frames.front().root_translation + m.frames.back().root_translation);
    mid.y() = 0;
    for (Pose& p : m.frames) p.root_translation -= mid;
  }
  m.notes.push_back(fmt::format("procedural basic motion '{}' (seed {}, variation {}, {} fps, {:.3f} s, cycle {:.3f} s)",
                                name, options.seed, options.seed == 0 ? 0.0 : options.variation, options.fps,
                                m.duration_s(), clip.period_s));
  if (shortfall > 0.005) {
    m.notes.push_back(fmt::format("a limb target was out of reach by up to {:.3f} m", shortfall));
  }
  if (options.facing_deg != 0) m = RotateMotion(m, options.facing_deg);
  ValidateMotion(m);
  return m;
}

Motion RotateMotion(const Motion& motion, double facing_deg) {
  Motion m = motion;
  const Quatd turn(Eigen::AngleAxisd(facing_deg * kPi / 180.0, Vec3d::UnitY()));
  // The root's world rotation is rest_rotation * pose rotation; turn it in the world.
  const Quatd rest = m.skeleton.rest_rotations.empty() ? Quatd::Identity() : m.skeleton.rest_rotations[0];
  for (Pose& p : m.frames) {
    p.root_translation = turn * p.root_translation;
    if (!p.rotations.empty()) p.rotations[0] = (rest.inverse() * turn * rest * p.rotations[0]).normalized();
  }
  m.notes.push_back(fmt::format("turned by {} deg about +Y", facing_deg));
  return m;
}

std::vector<std::string> ExpandMotionSpecs(const std::vector<std::string>& specs) {
  std::vector<std::string> out;
  for (const std::string& spec : specs) {
    if (spec.rfind(kBuiltinPrefix, 0) != 0) {
      out.push_back(spec);
      continue;
    }
    const std::string name = spec.substr(std::string(kBuiltinPrefix).size());
    if (name == "all") {
      for (const std::string& n : BasicMotionNames()) out.push_back(n);
    } else if (IsBasicMotionName(name)) {
      out.push_back(name);
    } else {
      throw InputError("--motion " + spec, "",
                       "unknown basic motion '" + name + "' (expected builtin:all or builtin:<name> with <name> one of: " +
                           JoinNames(BasicMotionNames()) + ")");
    }
  }
  return out;
}

}  // namespace vbc
