// Upper-body motions with the feet planted: punches, wave, twist.
//
// Punches start and end in a guard (fists before the chin, elbows down). Each punch is an event:
// the hand travels from the guard to a target relative to the shoulder in the chest frame (fast
// out, short hold, slower back) while the torso twists and leans into it; events repeat every
// cycle. Wave: the right arm is raised (elbow near shoulder height, forearm up, palm forward) and
// the forearm swings side to side about the elbow, the hand following with a lag, then the arm is
// lowered. Twist: the chest turns left and right over planted feet (the pelvis a quarter of it),
// the head turning along and the loose arms swinging behind the turn.
#include <algorithm>
#include <cmath>
#include <memory>

#include "vbc/motion/basic_motions_rig.h"

namespace vbc::basic_motions {
namespace {

struct PunchEvent {
  int side;
  double start;       // s into the cycle
  Vec3d target;       // hand from the shoulder, chest frame
  Vec3d elbow_pole;   // chest frame
  double twist = 0;   // deg, chest turned left
  double bend = 0;    // deg, forward lean
  double side_bend = 0;  // deg, lean to the left
  double hip_drop = 0;   // m
  double hip_yaw = 0;    // deg
};

// Extension profile of a punch: fast out, hold, slower back; 0 outside.
double PunchProfile(double tau, double rise, double hold, double back) {
  if (tau <= 0) return 0;
  if (tau < rise) return Smooth01(tau / rise);
  if (tau < rise + hold) return 1;
  return 1 - Smooth01((tau - rise - hold) / back);
}

struct PunchPlan {
  double period = 0.9;
  double cycles = 3;
  std::vector<PunchEvent> events;
};

PunchPlan MakePunchPlan(PunchKind kind, Jitter* j) {
  PunchPlan p;
  const double r = j->Scale(1.0);  // reach of the punches (fraction of the nominal)
  switch (kind) {
    case PunchKind::kOneHand:
      p.period = j->Scale(0.9);
      p.events = {{kRight, 0.15, r * Vec3d(0.08, -0.02, 0.50), {-1, -0.3, 0}, j->Scale(20), 4, 0, 0, j->Scale(8)}};
      break;
    case PunchKind::kBothHands:
      p.period = j->Scale(1.0);
      p.events = {{kLeft, 0.15, r * Vec3d(-0.06, -0.03, 0.50), {1, -0.3, 0}, 0, j->Scale(8), 0, 0.02, 0},
                  {kRight, 0.15, r * Vec3d(0.06, -0.03, 0.50), {-1, -0.3, 0}, 0, 0, 0, 0, 0}};
      break;
    case PunchKind::kUpDown:
      p.period = j->Scale(1.6);
      p.cycles = 2;
      p.events = {{kRight, 0.15, r * Vec3d(0.05, 0.50, 0.10), {-1, 0, -0.5}, 5, -4, j->Scale(5), -0.01, 3},
                  {kRight, 0.95, r * Vec3d(0.08, -0.40, 0.30), {-1, 0.2, -0.3}, 10, j->Scale(22), 0, 0.07, 4}};
      break;
    case PunchKind::kLeftRight:
      p.period = j->Scale(1.6);
      p.cycles = 2;
      p.events = {{kRight, 0.15, r * Vec3d(-0.50, 0.0, 0.10), {0, -1, -0.3}, -j->Scale(12), 0, -6, 0.01, -5},
                  {kLeft, 0.95, r * Vec3d(0.50, 0.0, 0.10), {0, -1, -0.3}, j->Scale(12), 0, 6, 0.01, 5}};
      break;
  }
  return p;
}

}  // namespace

Clip PunchClip(PunchKind kind, Jitter* jitter) {
  const PunchPlan plan = MakePunchPlan(kind, jitter);
  const double rise = jitter->Scale(0.17), hold = 0.12, back = jitter->Scale(0.30);
  const double h0 = StandingHipHeight(0.975);
  const Vec3d left_foot(0.13, Dims().ankle_height, 0.07), right_foot(-0.13, Dims().ankle_height, -0.07);
  Clip clip;
  clip.period_s = plan.period;
  clip.natural_cycles = plan.cycles;
  clip.pose_at = [=](double t_abs, PoseBuilder* b) {
    const double t = std::fmod(t_abs, plan.period);
    // Sum the events' effects (an event may spill over the cycle's end).
    double twist = 0, bend = 3, side_bend = 0, drop = 0.008 * std::sin(2 * kPi * t_abs / 0.5), yaw = 0;
    std::array<double, 2> ext = {0, 0};
    std::array<Vec3d, 2> target = {GuardHand(kLeft), GuardHand(kRight)};
    std::array<Vec3d, 2> pole = {GuardElbowPole(kLeft), GuardElbowPole(kRight)};
    for (const PunchEvent& e : plan.events) {
      double w = 0;
      for (double shift : {0.0, plan.period}) w = std::max(w, PunchProfile(t + shift - e.start, rise, hold, back));
      if (w <= 0) continue;
      ext[e.side] = w;
      target[e.side] = (1 - w) * GuardHand(e.side) + w * e.target;
      pole[e.side] = (1 - w) * GuardElbowPole(e.side) + w * e.elbow_pole;
      twist += w * e.twist;
      bend += w * e.bend;
      side_bend += w * e.side_bend;
      drop += w * e.hip_drop;
      yaw += w * e.hip_yaw;
    }
    b->SetRoot(PelvisAt(0, h0 - drop, 0.01 * (ext[0] + ext[1])), Ry(Deg(yaw)) * Rx(Deg(3)));
    SetSpine(b, Deg(bend), Deg(side_bend), Deg(twist - yaw), Deg(0.3 * twist), Deg(4));
    PlantFeet(b, left_foot, right_foot, 0);
    const Quatd chest = b->World(Ids().spine1);
    for (int side : {kLeft, kRight}) {
      SetClavicle(b, side, Deg(target[side].y() > 0.2 ? 12 * ext[side] : 0), Deg(8 * ext[side]));
      ReachArm(b, side, chest, target[side], pole[side]);
      b->SetHand(side, Quatd::Identity(), 1.4);
    }
  };
  return clip;
}

Clip WaveClip(Jitter* jitter) {
  const double tempo = jitter->Scale(1.0);
  const double wave_period = jitter->Scale(0.5);  // s per side-to-side swing
  const double amplitude = jitter->Scale(25);     // deg of elbow swing
  const double lift = jitter->Scale(80);          // deg of upper-arm abduction
  const double t_up = 0.45 * tempo, t_lower = 2.6 * tempo, t_down = 3.05 * tempo, period = 3.3 * tempo;
  const double h0 = StandingHipHeight(0.99);
  const Vec3d left_foot(0.11, Dims().ankle_height, 0.0), right_foot(-0.11, Dims().ankle_height, 0.0);
  Clip clip;
  clip.period_s = period;
  clip.natural_cycles = 1;
  clip.pose_at = [=](double t_abs, PoseBuilder* b) {
    const double t = std::fmod(t_abs, period);
    const double up = SmoothStep(0, t_up, t) * (1 - SmoothStep(t_lower, t_down, t));
    const double sway = 0.015 * std::sin(2 * kPi * t_abs / 2.2);
    b->SetRoot(PelvisAt(0.02 * up + sway, h0, 0), Rz(Deg(1.5) * up));
    SetSpine(b, Deg(2), Deg(-3) * up, Deg(-4) * up, Deg(-6) * up, Deg(3));
    PlantFeet(b, left_foot, right_foot, 0);
    const Quatd chest = b->World(Ids().spine1);
    // Right arm: from hanging to raised with the forearm up; the swing eases in and out.
    const double phase = 2 * kPi * (t - t_up) / (2 * wave_period);
    const double swing = SmoothStep(t_up - 0.1, t_up + 0.3, t) * (1 - SmoothStep(t_lower - 0.3, t_lower, t));
    const double elbow = (1 - up) * 15 + up * (95 + amplitude * swing * std::sin(phase));
    const Quatd arm_frame = chest * Rz(-Deg(8 + (lift - 8) * up)) * Rx(-Deg(5 + 20 * up));
    const Vec3d bend = ((1 - up) * (arm_frame * Vec3d::UnitZ()) + up * (chest * Vec3d(0, 1, 0.15))).normalized();
    SetClavicle(b, kRight, Deg(8) * up, 0);
    b->AimLimb(ArmLimb(kRight), arm_frame * -Vec3d::UnitY(), bend, Deg(elbow));
    b->SetHand(kRight, Ry(Deg(18) * up * swing * std::sin(phase - 0.8)), 0.15);
    HangArm(b, kLeft, chest, Deg(4), Deg(8), Deg(15));
    b->SetHand(kLeft, Quatd::Identity(), 0.35);
  };
  return clip;
}

Clip TwistClip(Jitter* jitter) {
  const double period = jitter->Scale(1.6);
  const double turn = jitter->Scale(50);  // deg, chest turn to each side
  const double lag = jitter->Shift(0.09, 0.5);  // cycles the arms lag the turn
  const double h0 = StandingHipHeight(0.98);
  const Vec3d left_foot(0.16, Dims().ankle_height, 0.0), right_foot(-0.16, Dims().ankle_height, 0.0);
  Clip clip;
  clip.period_s = period;
  clip.natural_cycles = 2;
  clip.pose_at = [=](double t, PoseBuilder* b) {
    const double c = t / period;
    // Ease in from facing front over the first quarter cycle.
    const double theta = Deg(turn) * std::sin(2 * kPi * c) * SmoothStep(0, 0.25, c);
    b->SetRoot(PelvisAt(0, h0 - 0.01 * std::abs(std::sin(2 * kPi * c)), 0), Ry(0.25 * theta) * Rx(Deg(2)));
    SetSpine(b, Deg(4), 0, 0.75 * theta, 0.8 * theta, Deg(3));
    PlantFeet(b, left_foot, right_foot, 0);
    const Quatd chest = b->World(Ids().spine1);
    const double w = std::sin(2 * kPi * (c - lag)) * SmoothStep(0, 0.3, c);
    for (int side : {kLeft, kRight}) {
      // Turning left (w > 0) the right arm swings across the front, the left one behind.
      const double swing = -SideSign(side) * 45 * w;
      HangArm(b, side, chest, Deg(swing), Deg(22 + 18 * std::abs(w)), Deg(30 + 30 * std::max(0.0, swing / 45)),
              0.5 * std::max(0.0, swing / 45));
      b->SetHand(side, Quatd::Identity(), 0.4);
    }
  };
  return clip;
}

}  // namespace vbc::basic_motions
