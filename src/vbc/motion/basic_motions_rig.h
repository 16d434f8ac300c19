// Internals of the basic motions (basic_motions*.cc only): the built-in skeleton in metres, a pose
// builder with limb aiming and two-bone IK, foot-on-floor helpers, keyframe tracks and seeded
// jitter.
//
// Frames: the skeleton's rest rotations are identity, so every joint frame is parallel to the
// world at rest (+X left, +Y up, +Z forward) and a joint's local rotation is its pose rotation.
// Angles are radians, lengths metres (the public motion converts to CMU units at the end).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "vbc/body/skeleton.h"
#include "vbc/geometry/types.h"

namespace vbc::basic_motions {

inline constexpr double kUnitM = 0.0564;  // metres per CMU BVH unit
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGravity = 9.81;  // m/s^2
inline constexpr int kLeft = 0, kRight = 1;
// +1 for the left side (+X), -1 for the right.
inline double SideSign(int side) { return side == kLeft ? 1.0 : -1.0; }
inline double Deg(double degrees) { return degrees * kPi / 180.0; }

// The built-in skeleton in metres (BasicMotionSkeleton() is this in CMU units) and its end sites.
const Skeleton& SkeletonM();
const std::vector<Vec3d>& EndSitesM();

// Joint indices of SkeletonM().
struct LegJoints { int hip_joint, up_leg, leg, foot, toe; };
struct ArmJoints { int shoulder, arm, fore_arm, hand, finger_base, index, thumb; };
struct JointIds {
  int hips, lower_back, spine, spine1, neck, neck1, head;
  std::array<LegJoints, 2> leg;  // kLeft, kRight
  std::array<ArmJoints, 2> arm;
};
const JointIds& Ids();

// Body measures used to design the motions (metres, rest pose).
struct BodyDims {
  double pelvis_height;     // root (Hips) above the floor
  double hip_joint_height;  // LeftUpLeg above the floor
  double hip_half_width;    // |x| of the hip joints
  double thigh, shin;       // bone lengths
  double ankle_height;      // LeftFoot above the floor
  Vec3d ball_from_ankle;    // LeftToeBase in the foot frame
  Vec3d heel_from_ankle;    // heel contact point (on the floor) in the foot frame
  double shoulder_height;   // LeftArm above the floor
  double shoulder_half_width;
  double upper_arm, forearm;
};
const BodyDims& Dims();

// Rotations about the world / local axes.
inline Quatd Rx(double a) { return Quatd(Eigen::AngleAxisd(a, Vec3d::UnitX())); }
inline Quatd Ry(double a) { return Quatd(Eigen::AngleAxisd(a, Vec3d::UnitY())); }
inline Quatd Rz(double a) { return Quatd(Eigen::AngleAxisd(a, Vec3d::UnitZ())); }
// Rotation taking the orthonormal pair (a1, b1) onto (a2, b2).
Quatd FrameAlign(const Vec3d& a1, const Vec3d& b1, const Vec3d& a2, const Vec3d& b2);

// A two-bone limb: upper joint, middle joint, end joint; rest direction of both bones (the rest
// limb is straight) and the rest bend direction (where the lower bone goes when the middle joint
// flexes: forward for elbows, backward for knees).
struct Limb {
  int upper, middle, end;
  Vec3d rest_dir, rest_bend;
  double upper_length, lower_length;
};
const Limb& LegLimb(int side);
const Limb& ArmLimb(int side);

// Builds one pose joint by joint. Set a joint only after its parents (world rotations and
// positions are computed from the joints above).
class PoseBuilder {
 public:
  PoseBuilder();
  void SetRoot(const Vec3d& position, const Quatd& rotation);
  void SetLocal(int joint, const Quatd& local);
  void SetWorld(int joint, const Quatd& world);
  Quatd World(int joint) const;
  Vec3d Position(int joint) const;
  // Upper bone along `dir`, lower bone flexed by `flex` toward `bend_hint` (made perpendicular
  // to dir), all in world coordinates. The bend also fixes the limb's twist.
  void AimLimb(const Limb& limb, const Vec3d& dir, const Vec3d& bend_hint, double flex);
  // Two-bone IK: the end joint reaches `target` (clamped to the limb's reach), the middle joint
  // pushed toward `pole`. Returns how far the target was out of reach (0 when reached).
  double ReachLimb(const Limb& limb, const Vec3d& target, const Vec3d& pole);
  // A leg planted or swinging: ankle at `ankle`, foot rotation `foot_world`, toe bent by
  // `toe_pitch` (+ = toes down relative to the foot), knee toward `knee_pole`.
  double PlaceLeg(int side, const Vec3d& ankle, const Quatd& foot_world, double toe_pitch,
                  const Vec3d& knee_pole);
  // A leg in the air with the foot bent relative to the shin: ankle toward `ankle`, foot local
  // rotation Rx(foot_pitch) (+ = pointed), slerped toward flat in the world by `flat` (1 = flat,
  // for feet leaving or reaching the floor), toe local Rx(toe_pitch). The ankle target is raised
  // when needed so that neither the ankle nor the ball dips below its rest height.
  double SwingLeg(int side, const Vec3d& ankle, double foot_pitch, double toe_pitch, double flat,
                  const Vec3d& knee_pole);
  // Fingers curled by `curl` (0 open, ~1.4 a fist), hand bent by `wrist` (local rotation).
  void SetHand(int side, const Quatd& wrist, double curl);
  // Worst IK shortfall so far (metres), for diagnostics.
  double max_shortfall() const { return max_shortfall_; }
  const Pose& pose() const { return pose_; }

 private:
  Pose pose_;
  double max_shortfall_ = 0;
};

// A foot on the floor: flat-foot ankle position `flat_ankle` (y = ankle height), turned by
// `yaw` about +Y and pitched by `pitch` (+ = heel up, rolling about the ball; - = toes up,
// rolling about the heel).
struct FootPlacement {
  Vec3d ankle;
  Quatd foot_world;
  double toe_pitch = 0;  // keeps the toes flat on the floor when rolling about the ball
};
FootPlacement GroundedFoot(const Vec3d& flat_ankle, double yaw, double pitch);
// A foot in the air; the ankle is raised when needed so that neither the ankle nor the ball dips
// below its rest height (the retargeter's floor is the lowest foot joint).
FootPlacement AirborneFoot(const Vec3d& ankle, double yaw, double pitch, double toe_pitch);

// Catmull-Rom keyframe track (non-uniform knots, tangents (p[i+1] - p[i-1]) / (t[i+1] -
// t[i-1])). Periodic tracks (period > 0) wrap around with keys in [0, period); others clamp
// with zero end tangents.
class Track {
 public:
  Track() = default;
  Track(std::vector<std::pair<double, double>> keys, double period = 0);
  double operator()(double t) const;

 private:
  std::vector<double> t_, v_;
  double period_ = 0;
};

// Three tracks over the same keys, for positions.
class Track3 {
 public:
  Track3() = default;
  Track3(const std::vector<std::pair<double, Vec3d>>& keys, double period = 0);
  Vec3d operator()(double t) const { return Vec3d(x_(t), y_(t), z_(t)); }

 private:
  Track x_, y_, z_;
};

// Piecewise cubic Hermite through knots (time, value, slope); clamped outside the knots. Used
// where velocities must match, e.g. a takeoff into ballistic flight.
class HermiteCurve {
 public:
  struct Knot {
    double t, value, slope;
  };
  explicit HermiteCurve(std::vector<Knot> knots);
  double operator()(double t) const;

 private:
  std::vector<Knot> k_;
};

// Smooth 0 -> 1 on [0, 1] (minimum jerk), clamped outside.
double Smooth01(double s);
// Smooth 0 -> 1 between a and b.
inline double SmoothStep(double a, double b, double x) { return Smooth01((x - a) / (b - a)); }

// Seeded jitter: seed 0 gives the nominal values; other seeds draw normal variations of relative
// size `variation` (clamped to 2.5 sigma); `salt` (e.g. a hash of the motion name) makes the
// same seed jitter different motions differently.
class Jitter {
 public:
  Jitter(uint32_t seed, uint32_t salt, double variation);
  // x * (1 + variation * n).
  double Scale(double x);
  // x + variation * unit * n.
  double Shift(double x, double unit);

 private:
  double Draw();
  bool active_;
  double variation_;
  std::mt19937 rng_;
};

// One generated motion: a cycle that repeats, the number of cycles of its natural length, and
// the pose at time t (seconds, t >= 0).
struct Clip {
  double period_s = 1;
  double natural_cycles = 2;
  bool travels = false;  // locomotion: the path is centred on the origin
  std::function<void(double t, PoseBuilder* pose)> pose_at;
};

// The generators (basic_motions_gait.cc, basic_motions_jumps.cc, basic_motions_upper.cc).
Clip WalkClip(Jitter* jitter);
Clip RunClip(Jitter* jitter);
Clip HopClip(Jitter* jitter);
Clip JumpClip(Jitter* jitter);
Clip KickClip(Jitter* jitter);
enum class PunchKind { kOneHand, kBothHands, kUpDown, kLeftRight };
Clip PunchClip(PunchKind kind, Jitter* jitter);
Clip WaveClip(Jitter* jitter);
Clip TwistClip(Jitter* jitter);

// Shared pieces of the stationary motions.
// Relaxed arm hanging down: swung forward by `swing` and out by `abduct` in the frame `frame`
// (the chest), elbow flexed by `elbow`, forearm bending forward and `inward` (0 = straight
// forward, 1 = 45 degrees toward the body's midline).
void HangArm(PoseBuilder* b, int side, const Quatd& frame, double swing, double abduct,
             double elbow, double inward = 0);
// Spine from the pelvis up: `bend` (+ = forward), `side_bend` (+ = toward the left) and `twist`
// (+ = chest turned left) spread over LowerBack, Spine and Spine1; the head then turned to look
// along `gaze_yaw` (world yaw) with `gaze_pitch` (+ = down).
void SetSpine(PoseBuilder* b, double bend, double side_bend, double twist, double gaze_yaw,
              double gaze_pitch);
// Clavicle raised by `elevate` and moved forward by `protract` (radians).
void SetClavicle(PoseBuilder* b, int side, double elevate, double protract);
// Hand at `hand_from_shoulder` (in the frame `frame`, from the shoulder joint), elbow pushed
// toward `elbow_pole` (same frame). Returns the IK shortfall.
double ReachArm(PoseBuilder* b, int side, const Quatd& frame, const Vec3d& hand_from_shoulder,
                const Vec3d& elbow_pole);
// Fighting guard: fists in front of the chin (hand from shoulder, chest frame) and the elbow
// pole (down, out, a little back).
Vec3d GuardHand(int side);
Vec3d GuardElbowPole(int side);
// Hip-joint height of a standing leg whose hip-to-ankle distance is `reach` of its full length.
double StandingHipHeight(double reach);
// The root (Hips) position for a hip-joint height `hip_height` (pelvis level).
Vec3d PelvisAt(double x, double hip_height, double z);
// Both feet planted flat at ankle positions `left` and `right` (world) with yaw `yaw`, knees
// toward the feet.
void PlantFeet(PoseBuilder* b, const Vec3d& left, const Vec3d& right, double yaw);

}  // namespace vbc::basic_motions
