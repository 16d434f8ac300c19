// Jumps and the kick: motions whose feet leave the floor.
//
// jump: countermovement crouch with the arms swung back, propulsion onto the toes with the arms
//   swung up, ballistic flight (the hip height is a parabola under g, its takeoff and landing
//   slopes match the stance curves), toe-first landing absorbed by a second crouch, recovery.
// hop: continuous hops on the right foot, travelling forward; the left leg hangs bent behind,
//   the arms are held out for balance; ballistic flight as for the jump.
// kick: right front kick from a guard stance: weight onto the left foot, knee chambered up,
//   leg extended with the torso leaning back, re-chambered and put down where it started.
#include <algorithm>
#include <cmath>
#include <memory>

#include "vbc/motion/basic_motions_rig.h"

namespace vbc::basic_motions {
namespace {

// The ankle of a flat foot whose ankle is at (x, ankle height, z).
Vec3d FlatAnkle(double x, double z) { return Vec3d(x, Dims().ankle_height, z); }

}  // namespace

Clip JumpClip(Jitter* jitter) {
  const double height = jitter->Scale(0.30);   // m, rise of the hips in flight
  const double crouch = jitter->Scale(0.24);   // m, countermovement depth
  const double land = jitter->Scale(0.18);     // m, landing absorption depth
  const double arm_up = jitter->Scale(150);    // deg, arm swing at takeoff
  const double lean = jitter->Scale(40);       // deg, trunk inclination in the crouch
  const double tempo = jitter->Scale(1.0);     // time scale of the ground phases
  const double half_width = jitter->Scale(0.11);

  const double v0 = std::sqrt(2 * kGravity * height), flight = 2 * v0 / kGravity;
  const double t_down = 0.10 * tempo, t_low = 0.50 * tempo, t_off = 0.75 * tempo;
  const double t_land = t_off + flight, t_absorb = t_land + 0.25 * tempo, t_up = t_land + 0.5 * tempo;
  const double period = t_land + 0.65 * tempo;
  const double h0 = StandingHipHeight(0.998), rise_at_off = 0.03;

  // Hip-joint height above standing, on the ground (before takeoff, after landing).
  const auto before = std::make_shared<HermiteCurve>(std::vector<HermiteCurve::Knot>{
      {0, 0, 0}, {t_down, 0, 0}, {t_low, -crouch, 0}, {t_off, rise_at_off, v0}});
  const auto after = std::make_shared<HermiteCurve>(std::vector<HermiteCurve::Knot>{
      {t_land, rise_at_off, -v0}, {t_absorb, -land, 0}, {t_up, 0, 0}, {period, 0, 0}});
  auto key = [](std::vector<std::pair<double, double>> k) { return std::make_shared<Track>(std::move(k)); };
  const auto arm = key({{0, 5}, {t_down, 5}, {t_low, -50}, {t_off, arm_up}, {t_off + 0.2, arm_up + 12},
                        {t_land, 70}, {t_absorb, 25}, {t_up, 5}, {period, 5}});
  const auto elbow = key({{0, 15}, {t_low, 25}, {t_off, 10}, {t_land, 25}, {t_absorb, 30}, {period, 15}});
  const auto abduct = key({{0, 9}, {t_low, 14}, {t_off, 12}, {t_land, 22}, {t_absorb, 14}, {period, 9}});
  const auto incline = key({{0, 3}, {t_down, 3}, {t_low, lean}, {t_off, 2}, {t_off + 0.2, -3}, {t_land, 8},
                            {t_absorb, 0.75 * lean}, {t_up, 3}, {period, 3}});
  const auto hips_z = key({{0, 0}, {t_down, 0}, {t_low, -0.10}, {t_off, 0.03}, {t_land, 0.03},
                           {t_absorb, -0.08}, {t_up, 0}, {period, 0}});

  Clip clip;
  clip.period_s = period;
  clip.natural_cycles = 2;
  clip.pose_at = [=](double t_abs, PoseBuilder* b) {
    const double t = std::fmod(t_abs, period);
    const bool airborne = t > t_off && t < t_land;
    const double tau = t - t_off;
    const double rise = airborne ? rise_at_off + v0 * tau - 0.5 * kGravity * tau * tau : (t <= t_off ? (*before)(t) : (*after)(t));
    const double inc = Deg((*incline)(t));
    b->SetRoot(PelvisAt(0, h0 + rise, (*hips_z)(t)), Rx(0.55 * inc));
    SetSpine(b, 0.45 * inc, 0, 0, 0, Deg(8) - 0.3 * inc);

    // Feet: flat, heels rising into the takeoff, toes pointed in flight, toe-first landing.
    double pitch = 0;
    if (t <= t_off) pitch = Deg(35) * SmoothStep(t_low + 0.05 * tempo, t_off, t);
    else if (t >= t_land) pitch = Deg(20) * (1 - SmoothStep(t_land, t_land + 0.09 * tempo, t));
    for (int side : {kLeft, kRight}) {
      const Vec3d flat = FlatAnkle(SideSign(side) * half_width, 0);
      const Vec3d pole(SideSign(side) * 0.2, 0, 1);
      if (!airborne) {
        const FootPlacement f = GroundedFoot(flat, 0, pitch);
        b->PlaceLeg(side, f.ankle, f.foot_world, f.toe_pitch, pole);
        continue;
      }
      const double s = tau / flight;
      const FootPlacement off = GroundedFoot(flat, 0, Deg(35)), on = GroundedFoot(flat, 0, Deg(20));
      const double tuck = 0.12 * std::sin(kPi * s);  // feet drawn up toward the hips
      Vec3d ankle = off.ankle + Smooth01(s) * (on.ankle - off.ankle);
      ankle.y() += rise - rise_at_off + tuck;
      const double foot_pitch = Deg(35 - 20 * std::sin(kPi * s) - 15 * s);
      const FootPlacement f = AirborneFoot(ankle, 0, foot_pitch, (1 - s) * off.toe_pitch + s * on.toe_pitch);
      b->PlaceLeg(side, f.ankle, f.foot_world, f.toe_pitch, pole);
    }

    // Arms swing back in the crouch and up through the takeoff.
    const Quatd chest = b->World(Ids().spine1);
    for (int side : {kLeft, kRight}) {
      HangArm(b, side, chest, Deg((*arm)(t)), Deg((*abduct)(t)), Deg((*elbow)(t)));
      b->SetHand(side, Quatd::Identity(), 0.4);
    }
  };
  return clip;
}

Clip HopClip(Jitter* jitter) {
  const double period = jitter->Scale(0.60);   // s per hop
  const double stance = 0.55 * period, flight = period - stance;
  const double advance = jitter->Scale(0.22);  // m forward per hop
  const double dip = jitter->Scale(0.09);      // m, knee bend at mid-stance
  const double knee_free = jitter->Scale(85);  // deg, the free leg's knee
  const double arm_out = jitter->Scale(35);    // deg, arm abduction
  const double start = jitter->Shift(0.3, 0.5);  // phase at t = 0 (0.3 = past the landing)
  const double v0 = 0.5 * kGravity * flight;
  const double h0 = StandingHipHeight(0.998), rise_at_contact = 0.02;
  const double foot_x = -0.04, pelvis_x = -0.04;
  const auto ground = std::make_shared<HermiteCurve>(std::vector<HermiteCurve::Knot>{
      {0, rise_at_contact, -v0}, {0.5 * stance, rise_at_contact - dip, 0}, {stance, rise_at_contact, v0}});
  // Stance foot pitch: lands on the ball, heel down, flat, heel up into the takeoff.
  auto stance_pitch = [stance](double tau) {
    return Deg(20) * (1 - SmoothStep(0, 0.3 * stance, tau)) + Deg(30) * SmoothStep(0.6 * stance, stance, tau);
  };

  Clip clip;
  clip.period_s = period;
  clip.natural_cycles = 4;
  clip.travels = true;
  clip.pose_at = [=](double t, PoseBuilder* b) {
    const double c = t / period + start;  // hops since the first landing
    const double k = std::floor(c), tau = (c - k) * period;
    const bool airborne = tau >= stance;
    const double tf = tau - stance;
    const double rise = airborne ? rise_at_contact + v0 * tf - 0.5 * kGravity * tf * tf : (*ground)(tau);
    // The pelvis passes over footprint k at mid-stance.
    const double z = advance * (c - 0.5 * stance / period);
    const double bounce = airborne ? std::sin(kPi * tf / flight) : 0.0;
    b->SetRoot(PelvisAt(pelvis_x, h0 + rise, z), Rx(Deg(6)) * Rz(Deg(-3)));
    SetSpine(b, Deg(6), Deg(-5), 0, 0, Deg(10));

    // Support leg (right).
    auto footprint = [&](double i) { return FlatAnkle(foot_x, advance * i); };
    const Vec3d pole(-0.15, 0, 1);
    if (!airborne) {
      const FootPlacement f = GroundedFoot(footprint(k), 0, stance_pitch(tau));
      b->PlaceLeg(kRight, f.ankle, f.foot_world, f.toe_pitch, pole);
    } else {
      const double s = tf / flight;
      const FootPlacement off = GroundedFoot(footprint(k), 0, Deg(30)), on = GroundedFoot(footprint(k + 1), 0, Deg(20));
      Vec3d ankle = off.ankle + Smooth01(s) * (on.ankle - off.ankle);
      ankle.y() += rise - rise_at_contact + 0.04 * bounce;
      const FootPlacement f = AirborneFoot(ankle, 0, Deg(30 - 10 * s), (1 - s) * off.toe_pitch + s * on.toe_pitch);
      b->PlaceLeg(kRight, f.ankle, f.foot_world, f.toe_pitch, pole);
    }
    // Free leg (left): thigh a little forward, knee bent, foot behind, pointed.
    const Quatd pelvis = b->World(Ids().hips);
    const Quatd thigh = pelvis * Rx(-Deg(22 + 8 * bounce));
    b->AimLimb(LegLimb(kLeft), thigh * -Vec3d::UnitY(), thigh * -Vec3d::UnitZ(), Deg(knee_free + 10 * bounce));
    b->SetLocal(Ids().leg[kLeft].foot, Rx(Deg(25)));
    b->SetLocal(Ids().leg[kLeft].toe, Quatd::Identity());

    // Arms out for balance, lifting in flight.
    const Quatd chest = b->World(Ids().spine1);
    for (int side : {kLeft, kRight}) {
      HangArm(b, side, chest, Deg(12), Deg(arm_out + 12 * bounce), Deg(50));
      b->SetHand(side, Quatd::Identity(), 0.5);
    }
  };
  return clip;
}

Clip KickClip(Jitter* jitter) {
  const double tempo = jitter->Scale(1.0);
  const double kick_height = jitter->Scale(0.88);  // m, ankle height at full extension
  const double lean_back = jitter->Scale(14);      // deg
  const double period = 1.8 * tempo;
  const double t_shift = 0.35 * tempo, t_lift = 0.45 * tempo, t_chamber = 0.72 * tempo, t_extend = 0.92 * tempo;
  const double t_rechamber = 1.10 * tempo, t_down = 1.42 * tempo, t_back = 1.62 * tempo;
  const double h0 = StandingHipHeight(0.975);
  const Vec3d left_foot = FlatAnkle(0.11, 0.06), right_foot = FlatAnkle(-0.11, -0.06);
  auto key = [](std::vector<std::pair<double, double>> k) { return std::make_shared<Track>(std::move(k)); };
  const auto hips_x = key({{0, 0}, {0.1 * tempo, 0}, {t_shift, 0.065}, {t_down, 0.065}, {t_back, 0}, {period, 0}});
  const auto hips_z = key({{0, 0}, {t_lift, 0.03}, {t_chamber, 0.02}, {t_extend, -0.06}, {t_rechamber, 0.0},
                           {t_down, 0.02}, {t_back, 0}, {period, 0}});
  const auto hips_drop = key({{0, 0}, {t_lift, 0.0}, {t_extend, 0.03}, {t_down, 0.01}, {period, 0}});
  const auto tilt = key({{0, 0}, {t_lift, 0}, {t_chamber, -4}, {t_extend, -lean_back}, {t_rechamber, -5},
                         {t_down, 0}, {period, 0}});
  const auto yaw = key({{0, 0}, {t_lift, 0}, {t_chamber, 4}, {t_extend, 10}, {t_rechamber, 4}, {t_down, 0}, {period, 0}});
  // Right ankle relative to the pelvis (x, z) and above the floor (y) while the foot is up.
  const double reach = 0.96 * (Dims().thigh + Dims().shin);
  const auto ankle = std::make_shared<Track3>(std::vector<std::pair<double, Vec3d>>{
      {t_lift, {-0.11, 0.08, -0.06}},
      {t_lift + 0.1 * tempo, {-0.10, 0.22, 0.0}},
      {t_chamber, {-0.09, 0.50, 0.27}},
      {t_extend, {-0.07, kick_height, 0.0}},  // z set from the reach below
      {t_rechamber, {-0.09, 0.50, 0.27}},
      {t_down - 0.1 * tempo, {-0.10, 0.22, 0.02}},
      {t_down, {-0.11, 0.08, -0.06}}});
  const auto foot_bend = key({{t_lift, 0}, {t_lift + 0.1 * tempo, 25}, {t_chamber, 35}, {t_extend, 45},
                              {t_rechamber, 35}, {t_down - 0.1 * tempo, 20}, {t_down, 0}});
  const auto toe_bend = key({{t_lift, 0}, {t_chamber, -10}, {t_extend, -35}, {t_rechamber, -10}, {t_down, 0}});

  Clip clip;
  clip.period_s = period;
  clip.natural_cycles = 2;
  clip.pose_at = [=](double t_abs, PoseBuilder* b) {
    const double t = std::fmod(t_abs, period);
    const double x = (*hips_x)(t), z = (*hips_z)(t);
    b->SetRoot(PelvisAt(x, h0 - (*hips_drop)(t), z), Ry(Deg((*yaw)(t))) * Rx(Deg((*tilt)(t))) * Rz(Deg(-2) * x / 0.065));
    SetSpine(b, Deg(-0.4 * (*tilt)(t) + 4), Deg(3) * x / 0.065, Deg(-0.8 * (*yaw)(t)), 0, Deg(5));

    // Support leg planted.
    const FootPlacement l = GroundedFoot(left_foot, 0, 0);
    b->PlaceLeg(kLeft, l.ankle, l.foot_world, l.toe_pitch, Vec3d(0.15, 0, 1));
    // Kicking leg: on the floor, or following the keyed ankle path.
    if (t <= t_lift || t >= t_down) {
      const FootPlacement r = GroundedFoot(right_foot, 0, 0);
      b->PlaceLeg(kRight, r.ankle, r.foot_world, r.toe_pitch, Vec3d(-0.15, 0, 1));
    } else {
      const Vec3d hip = b->Position(Ids().leg[kRight].up_leg);
      Vec3d a = (*ankle)(t);
      // At full extension the foot is `reach` from the hip; elsewhere keyed relative to the pelvis.
      const double w = std::exp(-std::pow((t - t_extend) / (0.12 * tempo), 2));
      const double dy = a.y() - hip.y();
      const double ext_z = std::sqrt(std::max(0.0, reach * reach - dy * dy));
      a.z() = (1 - w) * a.z() + w * ext_z;
      Vec3d target(x + a.x(), a.y(), hip.z() + a.z());
      // Near the floor the keys are the footprint itself, not pelvis-relative, and the foot flat.
      const double g = t < t_lift + 0.1 * tempo ? SmoothStep(t_lift, t_lift + 0.1 * tempo, t)
                                                 : 1 - SmoothStep(t_down - 0.1 * tempo, t_down, t);
      const Vec3d floor_target = right_foot + Vec3d(0, a.y() - Dims().ankle_height, 0);
      target = (1 - g) * floor_target + g * target;
      b->SwingLeg(kRight, target, Deg((*foot_bend)(t)), Deg((*toe_bend)(t)), 1 - g, Vec3d(-0.1, 0.6, 1));
    }

    // Guard; at the extension the right arm drops back for balance, the left stays up.
    const Quatd chest = b->World(Ids().spine1);
    const double w = std::exp(-std::pow((t - t_extend) / (0.2 * tempo), 2));
    ReachArm(b, kLeft, chest, GuardHand(kLeft) + w * Vec3d(0.02, -0.02, 0.04), GuardElbowPole(kLeft));
    ReachArm(b, kRight, chest, GuardHand(kRight) + w * Vec3d(-0.12, -0.22, -0.12), GuardElbowPole(kRight));
    for (int side : {kLeft, kRight}) b->SetHand(side, Quatd::Identity(), 1.4);
  };
  return clip;
}

}  // namespace vbc::basic_motions
