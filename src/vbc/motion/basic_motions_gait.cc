// Walk and run: a footstep-driven gait cycle.
//
// Each foot has a phase p in [0, 1) per stride (the right foot half a stride after the left).
// Stance (p < duty): the foot lands on its footprint (heel first for the walk), rolls flat, and
// rises onto the ball until toe-off; footprints lie one stride apart, so the planted foot never
// moves while the pelvis travels at the stride length over the cycle time. Swing: the ankle
// travels from the toe-off position to the next footprint on a lifted arc. The legs reach the
// ankles by IK. The pelvis bobs (twice per stride), sways toward the stance foot, turns with the
// swinging leg and drops on the swing side; its mean height is the highest at which both stance
// legs still reach their feet over the whole cycle. The chest counter-rotates, the head looks
// ahead, and the arms swing against the legs.
#include <algorithm>
#include <cmath>
#include <memory>

#include "vbc/motion/basic_motions_rig.h"

namespace vbc::basic_motions {
namespace {

struct GaitParams {
  double period = 1.06;          // s per stride (two steps)
  double speed = 1.3;            // m/s
  double duty = 0.61;            // stance fraction of the stride
  double strike_pitch = -15;     // deg, foot pitch at touch-down (- = toes up)
  double flat_at = 0.10;         // stride phase at which the foot is flat after touch-down
  double heel_off = 0.40;        // stride phase at which the heel starts to rise
  double toe_off_pitch = 45;     // deg, foot pitch at toe-off
  double lead = 0.25;            // stride phase at which the stance ankle passes under the pelvis
  double half_width = 0.075;     // m, |x| of the footprints' ankles
  double swing_start_speed = 0.6;  // swing ankle speed at toe-off, relative to the mean
  std::vector<std::pair<double, double>> swing_lift;   // (swing phase, ankle lift m)
  std::vector<std::pair<double, double>> swing_pitch;  // (swing phase, foot pitch deg)
  double bob = 0.025;            // m, pelvis vertical half range
  double low_at = 0.02;          // stride phase of the lowest pelvis (twice per stride)
  double reach = 0.999;          // stance legs reach at most this fraction of full length
  double swing_reach = 0.999;    // the same for swing legs
  double sway = 0.02;            // m, lateral pelvis shift toward the stance foot
  double yaw = 5, roll = 4, tilt = 4, tilt_amp = 1;  // deg, pelvis rotation
  double trunk_lean = 2;         // deg, forward lean of the spine
  double chest_counter = 1.5;    // chest twist relative to the pelvis, times -pelvis yaw
  double arm_swing = 17, arm_mean = 3, arm_abduct = 9;  // deg
  double elbow_mean = 20, elbow_amp = 8, arm_inward = 0.1;
  double arm_lag = 0.03;         // stride phase the arms lag behind the legs
  double fist = 0.35;            // finger curl
  double gaze_pitch = 4;         // deg, head looking slightly down
};

GaitParams WalkParams() {
  GaitParams g;
  g.swing_lift = {{0, 0}, {0.25, 0.065}, {0.55, 0.045}, {0.85, 0.015}, {1, 0}};
  g.swing_pitch = {{0, 45}, {0.3, 20}, {0.65, 0}, {1, -15}};
  return g;
}

GaitParams RunParams() {
  GaitParams g;
  g.period = 0.70;
  g.speed = 3.0;
  g.duty = 0.33;
  g.strike_pitch = -4;
  g.flat_at = 0.04;
  g.heel_off = 0.15;
  g.toe_off_pitch = 55;
  g.lead = 0.08;
  g.swing_reach = 0.99;
  g.half_width = 0.05;
  g.swing_start_speed = 0.5;
  g.swing_lift = {{0, 0}, {0.12, 0.09}, {0.3, 0.30}, {0.55, 0.22}, {0.8, 0.08}, {1, 0}};
  g.swing_pitch = {{0, 55}, {0.3, 30}, {0.7, 0}, {1, -4}};
  g.bob = 0.03;
  g.low_at = 0.15;  // mid-stance
  g.reach = 0.995;
  g.sway = 0.012;
  g.yaw = 9;
  g.roll = 5;
  g.tilt = 9;
  g.tilt_amp = 2;
  g.trunk_lean = 6;
  g.chest_counter = 1.8;
  g.arm_swing = 32;
  g.arm_mean = 2;
  g.arm_abduct = 12;
  g.elbow_mean = 75;
  g.elbow_amp = 14;
  g.arm_inward = 0.45;
  g.arm_lag = 0.02;
  g.fist = 1.0;
  g.gaze_pitch = 2;
  return g;
}

void JitterGait(Jitter* j, GaitParams* g) {
  g->period = j->Scale(g->period);
  g->speed = j->Scale(g->speed);
  g->half_width = j->Scale(g->half_width);
  g->bob = j->Scale(g->bob);
  g->sway = j->Scale(g->sway);
  g->yaw = j->Scale(g->yaw);
  g->roll = j->Scale(g->roll);
  g->trunk_lean = j->Shift(g->trunk_lean, 20);
  g->arm_swing = j->Scale(g->arm_swing);
  g->arm_abduct = j->Scale(g->arm_abduct);
  g->elbow_mean = j->Scale(g->elbow_mean);
  g->arm_lag = j->Shift(g->arm_lag, 0.2);
  g->gaze_pitch = j->Shift(g->gaze_pitch, 20);
}

class Gait {
 public:
  Gait(const GaitParams& p, double start_phase)
      : p_(p), start_(start_phase), lift_(p.swing_lift), pitch_(p.swing_pitch) {
    mean_hip_height_ = 0;
    mean_hip_height_ = FitHipHeight();
  }

  void Pose(double t, PoseBuilder* b) const {
    const double c = t / p_.period + start_;
    const Vec3d pelvis = PelvisPosition(c);
    const Quatd pelvis_rot = PelvisRotation(c);
    b->SetRoot(pelvis, pelvis_rot);

    // Spine: lean, compensate the pelvis drop, counter-rotate the chest; the head looks ahead.
    const double pelvis_yaw = PelvisYaw(c), pelvis_roll = Deg(p_.roll) * std::cos(2 * kPi * (c - 0.12));
    SetSpine(b, Deg(p_.trunk_lean), -0.7 * pelvis_roll, -p_.chest_counter * pelvis_yaw, 0, Deg(p_.gaze_pitch));

    // Legs.
    for (int side : {kLeft, kRight}) {
      const FootPlacement f = Foot(side, c);
      b->PlaceLeg(side, f.ankle, f.foot_world, f.toe_pitch, Vec3d(SideSign(side) * 0.12, 0, 1));
    }

    // Arms swing against the legs: the left arm is forward when the left leg is back (p = 0.5).
    const Quatd chest = b->World(Ids().spine1);
    for (int side : {kLeft, kRight}) {
      const double p = c + (side == kRight ? 0.5 : 0.0) - 0.5 - p_.arm_lag;
      const double w = std::cos(2 * kPi * p);
      HangArm(b, side, chest, Deg(p_.arm_mean + p_.arm_swing * w), Deg(p_.arm_abduct),
              Deg(p_.elbow_mean + p_.elbow_amp * w), p_.arm_inward);
      b->SetHand(side, Rx(Deg(-8)), p_.fist);
    }
  }

 private:
  double Stride() const { return p_.speed * p_.period; }

  double PelvisYaw(double c) const { return -Deg(p_.yaw) * std::cos(2 * kPi * c); }

  Quatd PelvisRotation(double c) const {
    const double roll = Deg(p_.roll) * std::cos(2 * kPi * (c - 0.12));
    const double tilt = Deg(p_.tilt + p_.tilt_amp * std::cos(4 * kPi * (c - p_.low_at)));
    return Ry(PelvisYaw(c)) * Rx(tilt) * Rz(roll);
  }

  // Hip-joint height above the mean: lowest at low_at and half a step later.
  double Bob(double c) const { return -p_.bob * std::cos(4 * kPi * (c - p_.low_at)); }

  Vec3d PelvisPosition(double c) const {
    const double x = p_.sway * std::cos(2 * kPi * (c - p_.lead));
    const double hip_below_pelvis = Dims().pelvis_height - Dims().hip_joint_height;
    return Vec3d(x, mean_hip_height_ + hip_below_pelvis + Bob(c), Stride() * c);
  }

  // Footprint k of a side: the flat-foot ankle position.
  Vec3d Footprint(int side, double k) const {
    const double stance_start = k - (side == kRight ? 0.5 : 0.0);
    return Vec3d(SideSign(side) * p_.half_width, Dims().ankle_height, Stride() * (stance_start + p_.lead));
  }

  double StancePitch(double q) const {
    if (q < p_.flat_at) return Deg(p_.strike_pitch) * (1 - Smooth01(q / p_.flat_at));
    if (q < p_.heel_off) return 0;
    const double u = (q - p_.heel_off) / (p_.duty - p_.heel_off);
    return Deg(p_.toe_off_pitch) * 0.5 * (1 - std::cos(kPi * u));
  }

  bool InStance(int side, double c) const {
    const double p = c + (side == kRight ? 0.5 : 0.0);
    return p - std::floor(p) < p_.duty;
  }

  FootPlacement Foot(int side, double c) const {
    const double p = c + (side == kRight ? 0.5 : 0.0);
    const double k = std::floor(p), q = p - k;
    if (q < p_.duty) return GroundedFoot(Footprint(side, k), 0, StancePitch(q));
    const double s = (q - p_.duty) / (1 - p_.duty);
    const Vec3d a0 = GroundedFoot(Footprint(side, k), 0, Deg(p_.toe_off_pitch)).ankle;
    const Vec3d a1 = GroundedFoot(Footprint(side, k + 1), 0, Deg(p_.strike_pitch)).ankle;
    // Hermite 0 -> 1 with slope v0 at the start and 0 at the end.
    const double v0 = p_.swing_start_speed;
    const double h = (v0 - 2) * s * s * s + (3 - 2 * v0) * s * s + v0 * s;
    Vec3d ankle = a0 + h * (a1 - a0);
    ankle.y() = a0.y() + Smooth01(s) * (a1.y() - a0.y()) + lift_(s);
    const double toe = -Deg(p_.toe_off_pitch) * (1 - Smooth01(s / 0.35));
    return AirborneFoot(ankle, 0, Deg(pitch_(s)), toe);
  }

  // The highest mean hip-joint height at which every leg reaches its foot within `reach` of its
  // full length (stance) or `swing_reach` (swing), over one stride.
  double FitHipHeight() const {
    double best = 1e9;
    constexpr int kSamples = 400;
    for (int i = 0; i < kSamples; ++i) {
      const double c = static_cast<double>(i) / kSamples;
      const Vec3d pelvis = PelvisPosition(c);  // with mean_hip_height_ = 0
      const Quatd rot = PelvisRotation(c);
      for (int side : {kLeft, kRight}) {
        const double limit = (InStance(side, c) ? p_.reach : p_.swing_reach) * (Dims().thigh + Dims().shin);
        const Vec3d hip = pelvis + rot * SkeletonM().rest_offsets[Ids().leg[side].up_leg];
        const Vec3d ankle = Foot(side, c).ankle;
        const double horizontal = Vec2d(hip.x() - ankle.x(), hip.z() - ankle.z()).norm();
        const double vertical = std::sqrt(std::max(0.0, limit * limit - horizontal * horizontal));
        best = std::min(best, ankle.y() + vertical - hip.y());
      }
    }
    return best;
  }

  GaitParams p_;
  double start_;
  Track lift_, pitch_;
  double mean_hip_height_;
};

Clip GaitClip(GaitParams params, Jitter* jitter, double cycles) {
  JitterGait(jitter, &params);
  const double start = jitter->Shift(0, 1.0);
  auto gait = std::make_shared<Gait>(params, start);
  Clip clip;
  clip.period_s = params.period;
  clip.natural_cycles = cycles;
  clip.travels = true;
  clip.pose_at = [gait](double t, PoseBuilder* b) { gait->Pose(t, b); };
  return clip;
}

}  // namespace

Clip WalkClip(Jitter* jitter) { return GaitClip(WalkParams(), jitter, 2); }
Clip RunClip(Jitter* jitter) { return GaitClip(RunParams(), jitter, 3); }

}  // namespace vbc::basic_motions
