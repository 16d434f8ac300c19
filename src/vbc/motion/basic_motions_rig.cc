#include "vbc/motion/basic_motions_rig.h"

#include <algorithm>
#include <cmath>

#include "vbc/geometry/rotation.h"
#include "vbc/util/exception.h"

namespace vbc::basic_motions {
namespace {

// The built-in skeleton, metres, T-pose, identity rest rotations. Proportions of a 1.75 m adult
// (hips 0.98 m, shoulders 1.41 m, head top 1.73 m); zero-length joints where the cgspeed cmu_mb
// clips have them (LHipJoint, LowerBack, Neck, LeftShoulder, LeftFingerBase, LThumb).
struct JointDef {
  const char* name;
  const char* parent;
  Vec3d offset;
  Vec3d end_site;  // zero unless a leaf
};

std::vector<JointDef> LeftLegDefs(double s) {
  return {{s > 0 ? "LHipJoint" : "RHipJoint", "Hips", {0, 0, 0}, {0, 0, 0}},
          {s > 0 ? "LeftUpLeg" : "RightUpLeg", s > 0 ? "LHipJoint" : "RHipJoint", {s * 0.09, -0.08, 0}, {0, 0, 0}},
          {s > 0 ? "LeftLeg" : "RightLeg", s > 0 ? "LeftUpLeg" : "RightUpLeg", {0, -0.40, 0}, {0, 0, 0}},
          {s > 0 ? "LeftFoot" : "RightFoot", s > 0 ? "LeftLeg" : "RightLeg", {0, -0.42, 0}, {0, 0, 0}},
          {s > 0 ? "LeftToeBase" : "RightToeBase", s > 0 ? "LeftFoot" : "RightFoot", {0, -0.055, 0.13},
           {0, -0.01, 0.06}}};
}

std::vector<JointDef> ArmDefs(double s) {
  const bool l = s > 0;
  return {{l ? "LeftShoulder" : "RightShoulder", "Spine1", {0, 0, 0}, {0, 0, 0}},
          {l ? "LeftArm" : "RightArm", l ? "LeftShoulder" : "RightShoulder", {s * 0.17, 0.19, -0.01}, {0, 0, 0}},
          {l ? "LeftForeArm" : "RightForeArm", l ? "LeftArm" : "RightArm", {s * 0.29, 0, 0}, {0, 0, 0}},
          {l ? "LeftHand" : "RightHand", l ? "LeftForeArm" : "RightForeArm", {s * 0.25, 0, 0}, {0, 0, 0}},
          {l ? "LeftFingerBase" : "RightFingerBase", l ? "LeftHand" : "RightHand", {0, 0, 0}, {0, 0, 0}},
          {l ? "LeftHandIndex1" : "RightHandIndex1", l ? "LeftFingerBase" : "RightFingerBase", {s * 0.045, 0, 0},
           {s * 0.04, 0, 0}},
          {l ? "LThumb" : "RThumb", l ? "LeftHand" : "RightHand", {0, 0, 0}, {s * 0.03, 0, 0.03}}};
}

struct BuiltSkeleton {
  Skeleton skeleton;
  std::vector<Vec3d> end_sites;
};

const BuiltSkeleton& Built() {
  static const BuiltSkeleton built = [] {
    std::vector<JointDef> defs = {{"Hips", "", {0, 0.98, 0}, {0, 0, 0}}};
    for (double s : {1.0, -1.0}) {
      for (const JointDef& d : LeftLegDefs(s)) defs.push_back(d);
    }
    for (const JointDef& d : std::vector<JointDef>{{"LowerBack", "Hips", {0, 0, 0}, {0, 0, 0}},
                                                   {"Spine", "LowerBack", {0, 0.12, -0.005}, {0, 0, 0}},
                                                   {"Spine1", "Spine", {0, 0.12, 0}, {0, 0, 0}},
                                                   {"Neck", "Spine1", {0, 0, 0}, {0, 0, 0}},
                                                   {"Neck1", "Neck", {0, 0.22, 0.01}, {0, 0, 0}},
                                                   {"Head", "Neck1", {0, 0.10, 0.01}, {0, 0.19, 0.01}}}) {
      defs.push_back(d);
    }
    for (double s : {1.0, -1.0}) {
      for (const JointDef& d : ArmDefs(s)) defs.push_back(d);
    }
    BuiltSkeleton b;
    Skeleton& sk = b.skeleton;
    for (const JointDef& d : defs) {
      sk.joint_names.push_back(d.name);
      sk.parents.push_back(d.parent[0] == '\0' ? -1 : sk.FindJoint(d.parent));
      sk.rest_offsets.push_back(d.offset);
      sk.rest_rotations.push_back(Quatd::Identity());
      b.end_sites.push_back(d.end_site);
    }
    sk.Validate();
    VBC_CHECK_EQ(sk.num_joints(), 31);
    return b;
  }();
  return built;
}

}  // namespace

const Skeleton& SkeletonM() { return Built().skeleton; }
const std::vector<Vec3d>& EndSitesM() { return Built().end_sites; }

const JointIds& Ids() {
  static const JointIds ids = [] {
    const Skeleton& s = SkeletonM();
    auto f = [&](const std::string& n) {
      const int j = s.FindJoint(n);
      VBC_CHECK_GE(j, 0);
      return j;
    };
    JointIds i;
    i.hips = f("Hips");
    i.lower_back = f("LowerBack");
    i.spine = f("Spine");
    i.spine1 = f("Spine1");
    i.neck = f("Neck");
    i.neck1 = f("Neck1");
    i.head = f("Head");
    for (int side : {kLeft, kRight}) {
      const std::string lr = side == kLeft ? "Left" : "Right", l = side == kLeft ? "L" : "R";
      i.leg[side] = {f(l + "HipJoint"), f(lr + "UpLeg"), f(lr + "Leg"), f(lr + "Foot"), f(lr + "ToeBase")};
      i.arm[side] = {f(lr + "Shoulder"), f(lr + "Arm"),   f(lr + "ForeArm"), f(lr + "Hand"),
                     f(lr + "FingerBase"), f(lr + "HandIndex1"), f(l + "Thumb")};
    }
    return i;
  }();
  return ids;
}

const BodyDims& Dims() {
  static const BodyDims dims = [] {
    const Skeleton& s = SkeletonM();
    const std::vector<Vec3d> p = JointPositions(RestWorldFromJoint(s));
    const JointIds& i = Ids();
    BodyDims d;
    d.pelvis_height = p[i.hips].y();
    d.hip_joint_height = p[i.leg[kLeft].up_leg].y();
    d.hip_half_width = p[i.leg[kLeft].up_leg].x();
    d.thigh = s.rest_offsets[i.leg[kLeft].leg].norm();
    d.shin = s.rest_offsets[i.leg[kLeft].foot].norm();
    d.ankle_height = p[i.leg[kLeft].foot].y();
    d.ball_from_ankle = s.rest_offsets[i.leg[kLeft].toe];
    d.heel_from_ankle = Vec3d(0, -d.ankle_height, -0.05);
    d.shoulder_height = p[i.arm[kLeft].arm].y();
    d.shoulder_half_width = p[i.arm[kLeft].arm].x();
    d.upper_arm = s.rest_offsets[i.arm[kLeft].fore_arm].norm();
    d.forearm = s.rest_offsets[i.arm[kLeft].hand].norm();
    return d;
  }();
  return dims;
}

Quatd FrameAlign(const Vec3d& a1, const Vec3d& b1, const Vec3d& a2, const Vec3d& b2) {
  Mat3d m1, m2;
  m1 << a1, b1, a1.cross(b1);
  m2 << a2, b2, a2.cross(b2);
  return Quatd(Mat3d(m2 * m1.transpose())).normalized();
}

const Limb& LegLimb(int side) {
  static const std::array<Limb, 2> limbs = [] {
    std::array<Limb, 2> l;
    const BodyDims& d = Dims();
    for (int s : {kLeft, kRight}) {
      const LegJoints& j = Ids().leg[s];
      l[s] = {j.up_leg, j.leg, j.foot, -Vec3d::UnitY(), -Vec3d::UnitZ(), d.thigh, d.shin};
    }
    return l;
  }();
  return limbs[side];
}

const Limb& ArmLimb(int side) {
  static const std::array<Limb, 2> limbs = [] {
    std::array<Limb, 2> l;
    const BodyDims& d = Dims();
    for (int s : {kLeft, kRight}) {
      const ArmJoints& j = Ids().arm[s];
      l[s] = {j.arm, j.fore_arm, j.hand, SideSign(s) * Vec3d::UnitX(), Vec3d::UnitZ(), d.upper_arm, d.forearm};
    }
    return l;
  }();
  return limbs[side];
}

// ---- PoseBuilder

PoseBuilder::PoseBuilder() : pose_(RestPose(SkeletonM())) {}

void PoseBuilder::SetRoot(const Vec3d& position, const Quatd& rotation) {
  pose_.root_translation = position;
  pose_.rotations[0] = rotation.normalized();
}

void PoseBuilder::SetLocal(int joint, const Quatd& local) { pose_.rotations[joint] = local.normalized(); }

void PoseBuilder::SetWorld(int joint, const Quatd& world) {
  const int parent = SkeletonM().parents[joint];
  pose_.rotations[joint] = parent < 0 ? world.normalized() : (World(parent).inverse() * world).normalized();
}

Quatd PoseBuilder::World(int joint) const {
  Quatd q = pose_.rotations[joint];
  for (int p = SkeletonM().parents[joint]; p >= 0; p = SkeletonM().parents[p]) q = pose_.rotations[p] * q;
  return q;
}

Vec3d PoseBuilder::Position(int joint) const {
  const Skeleton& s = SkeletonM();
  if (joint == 0) return pose_.root_translation;
  const int parent = s.parents[joint];
  return Position(parent) + World(parent) * s.rest_offsets[joint];
}

void PoseBuilder::AimLimb(const Limb& limb, const Vec3d& dir, const Vec3d& bend_hint, double flex) {
  const Vec3d d = dir.normalized();
  Vec3d b = bend_hint - bend_hint.dot(d) * d;
  if (b.norm() < 1e-9) b = d.unitOrthogonal();
  b.normalize();
  SetWorld(limb.upper, FrameAlign(limb.rest_dir, limb.rest_bend, d, b));
  SetLocal(limb.middle, Quatd(Eigen::AngleAxisd(flex, limb.rest_dir.cross(limb.rest_bend).normalized())));
}

double PoseBuilder::ReachLimb(const Limb& limb, const Vec3d& target, const Vec3d& pole) {
  const double l1 = limb.upper_length, l2 = limb.lower_length;
  const Vec3d a = Position(limb.upper);
  Vec3d to = target - a;
  double dist = to.norm();
  const Vec3d u = dist > 1e-9 ? Vec3d(to / dist) : Vec3d(limb.rest_dir);
  const double max_reach = 0.9995 * (l1 + l2), min_reach = 1.02 * std::abs(l1 - l2) + 1e-6;
  const double shortfall = std::max(0.0, dist - max_reach);
  dist = std::clamp(dist, min_reach, max_reach);
  Vec3d v = pole - pole.dot(u) * u;
  if (v.norm() < 1e-9) v = u.unitOrthogonal();
  v.normalize();
  const double cos_a = std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist), -1.0, 1.0);
  const Vec3d middle = a + l1 * (cos_a * u + std::sqrt(1 - cos_a * cos_a) * v);
  const Vec3d d1 = (middle - a) / l1, d2 = (a + dist * u - middle) / l2;
  const double flex = std::acos(std::clamp(d1.dot(d2), -1.0, 1.0));
  Vec3d bend = d2 - d2.dot(d1) * d1;
  if (bend.norm() < 1e-6) bend = -v;
  AimLimb(limb, d1, bend, flex);
  max_shortfall_ = std::max(max_shortfall_, shortfall);
  return shortfall;
}

double PoseBuilder::PlaceLeg(int side, const Vec3d& ankle, const Quatd& foot_world, double toe_pitch,
                             const Vec3d& knee_pole) {
  const double shortfall = ReachLimb(LegLimb(side), ankle, knee_pole);
  SetWorld(Ids().leg[side].foot, foot_world);
  SetLocal(Ids().leg[side].toe, Rx(toe_pitch));
  return shortfall;
}

double PoseBuilder::SwingLeg(int side, const Vec3d& ankle, double foot_pitch, double toe_pitch, double flat,
                             const Vec3d& knee_pole) {
  const LegJoints& j = Ids().leg[side];
  const BodyDims& d = Dims();
  Vec3d target = ankle;
  double shortfall = 0;
  for (int iteration = 0; iteration < 4; ++iteration) {
    shortfall = ReachLimb(LegLimb(side), target, knee_pole);
    SetLocal(j.foot, Rx(foot_pitch));
    if (flat > 0) SetWorld(j.foot, Slerp(World(j.foot), Quatd::Identity(), flat));
    SetLocal(j.toe, Rx(toe_pitch));
    const double below = std::max(d.ankle_height - Position(j.foot).y(),
                                  d.ankle_height + d.ball_from_ankle.y() - Position(j.toe).y());
    if (below <= 1e-6) break;
    target.y() += below;
  }
  return shortfall;
}

void PoseBuilder::SetHand(int side, const Quatd& wrist, double curl) {
  const ArmJoints& a = Ids().arm[side];
  // Fingers curl toward the palm (rest palm faces -Y): about -Z for the left hand, +Z for the right.
  const Vec3d axis = -SideSign(side) * Vec3d::UnitZ();
  SetLocal(a.hand, wrist);
  SetLocal(a.finger_base, Quatd(Eigen::AngleAxisd(curl, axis)));
  SetLocal(a.thumb, Quatd(Eigen::AngleAxisd(0.4 * curl, axis)));
}

// ---- Feet

FootPlacement GroundedFoot(const Vec3d& flat_ankle, double yaw, double pitch) {
  const BodyDims& d = Dims();
  const Quatd y = Ry(yaw), foot = y * Rx(pitch);
  FootPlacement f;
  f.foot_world = foot;
  if (pitch >= 0) {  // roll about the ball; the toes stay flat
    const Vec3d ball = flat_ankle + y * d.ball_from_ankle;
    f.ankle = ball - foot * d.ball_from_ankle;
    f.toe_pitch = -pitch;
  } else {  // roll about the heel
    const Vec3d heel = flat_ankle + y * d.heel_from_ankle;
    f.ankle = heel - foot * d.heel_from_ankle;
  }
  return f;
}

FootPlacement AirborneFoot(const Vec3d& ankle, double yaw, double pitch, double toe_pitch) {
  const BodyDims& d = Dims();
  FootPlacement f;
  f.foot_world = Ry(yaw) * Rx(pitch);
  f.ankle = ankle;
  f.toe_pitch = toe_pitch;
  const double ball_y = (ankle + f.foot_world * d.ball_from_ankle).y();
  const double rest_ball_y = d.ankle_height + d.ball_from_ankle.y();
  f.ankle.y() += std::max({0.0, rest_ball_y - ball_y, d.ankle_height - ankle.y()});
  return f;
}

// ---- Tracks and easing

Track::Track(std::vector<std::pair<double, double>> keys, double period) : period_(period) {
  VBC_CHECK(!keys.empty());
  std::sort(keys.begin(), keys.end());
  for (const auto& [t, v] : keys) {
    t_.push_back(t);
    v_.push_back(v);
  }
  if (period_ > 0) VBC_CHECK(t_.front() >= 0 && t_.back() < period_);
}

double Track::operator()(double t) const {
  const int n = static_cast<int>(t_.size());
  if (n == 1) return v_[0];
  // Knot i with wrapped time and value, for periodic tracks; clamped otherwise.
  auto knot_t = [&](int i) {
    if (period_ <= 0) return t_[std::clamp(i, 0, n - 1)];
    const int k = ((i % n) + n) % n;
    return t_[k] + period_ * std::floor(static_cast<double>(i) / n);
  };
  auto knot_v = [&](int i) { return period_ > 0 ? v_[((i % n) + n) % n] : v_[std::clamp(i, 0, n - 1)]; };
  auto tangent = [&](int i) {
    if (period_ <= 0 && (i <= 0 || i >= n - 1)) return 0.0;
    return (knot_v(i + 1) - knot_v(i - 1)) / (knot_t(i + 1) - knot_t(i - 1));
  };
  int i;
  if (period_ > 0) {
    t = t - period_ * std::floor(t / period_);
    if (t < t_[0]) t += period_;
    i = static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  } else {
    if (t <= t_[0]) return v_[0];
    if (t >= t_[n - 1]) return v_[n - 1];
    i = static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  }
  const double t0 = knot_t(i), t1 = knot_t(i + 1), h = t1 - t0;
  const double s = (t - t0) / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * knot_v(i) + (s3 - 2 * s2 + s) * h * tangent(i) +
         (-2 * s3 + 3 * s2) * knot_v(i + 1) + (s3 - s2) * h * tangent(i + 1);
}

Track3::Track3(const std::vector<std::pair<double, Vec3d>>& keys, double period) {
  std::vector<std::pair<double, double>> x, y, z;
  for (const auto& [t, v] : keys) {
    x.push_back({t, v.x()});
    y.push_back({t, v.y()});
    z.push_back({t, v.z()});
  }
  x_ = Track(x, period);
  y_ = Track(y, period);
  z_ = Track(z, period);
}

HermiteCurve::HermiteCurve(std::vector<Knot> knots) : k_(std::move(knots)) {
  VBC_CHECK(!k_.empty());
  for (size_t i = 1; i < k_.size(); ++i) VBC_CHECK_LT(k_[i - 1].t, k_[i].t);
}

double HermiteCurve::operator()(double t) const {
  if (t <= k_.front().t) return k_.front().value;
  if (t >= k_.back().t) return k_.back().value;
  size_t i = 0;
  while (k_[i + 1].t < t) ++i;
  const Knot &a = k_[i], &b = k_[i + 1];
  const double h = b.t - a.t, s = (t - a.t) / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * a.value + (s3 - 2 * s2 + s) * h * a.slope + (-2 * s3 + 3 * s2) * b.value +
         (s3 - s2) * h * b.slope;
}

double Smooth01(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// ---- Jitter

Jitter::Jitter(uint32_t seed, uint32_t salt, double variation) : active_(seed != 0), variation_(variation) {
  std::seed_seq seq{seed, salt};
  rng_.seed(seq);
}

double Jitter::Draw() {
  if (!active_) return 0;
  std::normal_distribution<double> n;
  return std::clamp(n(rng_), -2.5, 2.5);
}

double Jitter::Scale(double x) { return x * (1 + variation_ * Draw()); }
double Jitter::Shift(double x, double unit) { return x + variation_ * unit * Draw(); }

// ---- Shared pieces

void HangArm(PoseBuilder* b, int side, const Quatd& frame, double swing, double abduct, double elbow,
             double inward) {
  const Quatd r = frame * Rz(SideSign(side) * abduct) * Rx(-swing);
  b->AimLimb(ArmLimb(side), r * -Vec3d::UnitY(), r * Vec3d(-SideSign(side) * inward, 0, 1), elbow);
}

void SetSpine(PoseBuilder* b, double bend, double side_bend, double twist, double gaze_yaw, double gaze_pitch) {
  const JointIds& j = Ids();
  const double w[3] = {0.3, 0.35, 0.35};
  const int joints[3] = {j.lower_back, j.spine, j.spine1};
  for (int k = 0; k < 3; ++k) {
    b->SetLocal(joints[k], Ry(w[k] * twist) * Rx(w[k] * bend) * Rz(-w[k] * side_bend));
  }
  b->SetLocal(j.neck, Quatd::Identity());
  const Quatd head = Ry(gaze_yaw) * Rx(gaze_pitch);
  b->SetLocal(j.neck1, Slerp(Quatd::Identity(), b->World(j.neck).inverse() * head, 0.5));
  b->SetWorld(j.head, head);
}

void SetClavicle(PoseBuilder* b, int side, double elevate, double protract) {
  const double s = SideSign(side);
  b->SetLocal(Ids().arm[side].shoulder, Rz(s * elevate) * Ry(-s * protract));
}

double ReachArm(PoseBuilder* b, int side, const Quatd& frame, const Vec3d& hand_from_shoulder,
                const Vec3d& elbow_pole) {
  const Vec3d shoulder = b->Position(Ids().arm[side].arm);
  return b->ReachLimb(ArmLimb(side), shoulder + frame * hand_from_shoulder, frame * elbow_pole);
}

Vec3d GuardHand(int side) { return Vec3d(-SideSign(side) * 0.03, -0.08, 0.28); }
Vec3d GuardElbowPole(int side) { return Vec3d(SideSign(side) * 0.5, -1, -0.2); }

double StandingHipHeight(double reach) { return Dims().ankle_height + reach * (Dims().thigh + Dims().shin); }

Vec3d PelvisAt(double x, double hip_height, double z) {
  return Vec3d(x, hip_height + Dims().pelvis_height - Dims().hip_joint_height, z);
}

void PlantFeet(PoseBuilder* b, const Vec3d& left, const Vec3d& right, double yaw) {
  for (int side : {kLeft, kRight}) {
    const FootPlacement f = GroundedFoot(side == kLeft ? left : right, yaw, 0);
    b->PlaceLeg(side, f.ankle, f.foot_world, f.toe_pitch, Ry(yaw) * Vec3d(SideSign(side) * 0.15, 0, 1));
  }
}

}  // namespace vbc::basic_motions
