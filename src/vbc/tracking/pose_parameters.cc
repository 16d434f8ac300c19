#include "vbc/tracking/pose_parameters.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Geometry>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

// One row of the joint-limit table: rest-aligned axis-angle bounds (X = left, Y = up, Z = forward).
struct LimitRow {
  const char* name;
  Vec3d lower, upper;
};

// Loose anatomical ranges (radians). They forbid what a body cannot do (a knee bent forward, a
// spine folded in half, a head turned backward) and admit everything motion capture shows; the
// test TruePosesOfTheBuiltinMotionsLieWithinTheLimits holds them to that.
const LimitRow kLimitRows[] = {
    {"free", Vec3d::Constant(-10), Vec3d::Constant(10)},
    // Per joint of a chain (a spine of three joints bends three times this).
    {"spine", Vec3d(-0.5, -0.5, -0.4), Vec3d(0.7, 0.5, 0.4)},
    {"neck", Vec3d(-0.7, -0.8, -0.5), Vec3d(0.7, 0.8, 0.5)},
    {"clavicle", Vec3d(-0.8, -0.8, -1.5), Vec3d(0.8, 0.8, 1.5)},
    {"shoulder", Vec3d::Constant(-3.2), Vec3d::Constant(3.2)},
    // Hinges: flexion (the bend from a straight limb, whatever the rest pose's own bend; see
    // RestBend), twist, sideways. An elbow folded past 2.65 rad (152 degrees) would pass through
    // the upper arm; the built-in and CMU motions reach 2.51 (docs/results.md).
    {"elbow", Vec3d(-0.2, -1.8, -0.5), Vec3d(2.65, 1.8, 0.5)},
    {"wrist", Vec3d::Constant(-1.8), Vec3d::Constant(1.8)},
    {"hip", Vec3d(-2.7, -1.3, -1.3), Vec3d(1.3, 1.3, 1.3)},
    {"knee", Vec3d(-0.3, -0.8, -0.5), Vec3d(2.85, 0.8, 0.5)},
    {"ankle", Vec3d(-1.2, -0.9, -0.8), Vec3d(1.2, 0.9, 0.8)},
    {"toe", Vec3d::Constant(-1.0), Vec3d::Constant(1.0)},
    {"finger", Vec3d::Constant(-1.6), Vec3d::Constant(1.6)},
};

const LimitRow& Row(const char* name) {
  for (const LimitRow& r : kLimitRows) {
    if (std::string(r.name) == name) return r;
  }
  throw LogicError(std::string("no joint-limit row ") + name);
}

// The limit row of a free joint: canonical joints by what they are, others by their body part.
const char* LimitRowName(int joint, int canonical, BodyPart part) {
  using C = CanonicalJoint;
  if (canonical >= 0) {
    switch (static_cast<C>(canonical)) {
      case C::kPelvis: return "free";
      case C::kChest: return "spine";
      case C::kNeck: case C::kHead: return "neck";
      case C::kLeftShoulder: case C::kRightShoulder: return "shoulder";
      case C::kLeftElbow: case C::kRightElbow: return "elbow";
      case C::kLeftWrist: case C::kRightWrist: return "wrist";
      case C::kLeftHip: case C::kRightHip: return "hip";
      case C::kLeftKnee: case C::kRightKnee: return "knee";
      case C::kLeftAnkle: case C::kRightAnkle: return "ankle";
    }
  }
  switch (part) {
    case BodyPart::kAbdomen: return "spine";
    case BodyPart::kChest: return "clavicle";
    case BodyPart::kNeck: case BodyPart::kHead: return "neck";
    case BodyPart::kLeftFoot: case BodyPart::kRightFoot: return "toe";
    case BodyPart::kLeftHand: case BodyPart::kRightHand: return "finger";
    default: return "clavicle";
  }
}

Vec3d AxisAngleOf(const Quatd& q) {
  Eigen::AngleAxisd aa(q.normalized());
  double angle = aa.angle();
  Vec3d axis = aa.axis();
  if (angle > M_PI) {  // the shorter way round
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return axis * angle;
}

Quatd QuatOf(const Vec3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Quatd::Identity();
  return Quatd(Eigen::AngleAxisd(angle, w / angle));
}

// A hinge's bend at rest: the signed angle about its axis `a` from the bone above it (`u`) to the
// bone below (`d`); 0 for a straight limb, > 0 bent the way the hinge flexes.
double RestBend(const Vec3d& u, const Vec3d& d, const Vec3d& a) {
  if (!u.allFinite()) return 0;
  return std::atan2(u.cross(d).dot(a), u.dot(d));
}

}  // namespace

PoseParameterization MakePoseParameterization(const Actor& actor, double skin_share) {
  const Skeleton& skeleton = actor.skeleton;
  const int n = skeleton.num_joints();
  if (!(skin_share > 0 && skin_share <= 1))
    VBC_THROW_INPUT("skin_share {} must be in (0, 1]", skin_share);
  PoseParameterization param;
  param.block_of_joint.assign(n, -1);
  std::vector<int> canonical_of(n, -1);
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const int j = actor.canonical_joints[c];
    if (j < 0 || j >= n)
      throw InputError(actor.name, "", fmt::format("canonical joint {} is not mapped onto the skeleton", CanonicalJointName(static_cast<CanonicalJoint>(c))));
    canonical_of[j] = c;
  }
  const int pelvis = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];

  // Free: canonical joints and their ancestors up to the pelvis (joints above it stay fixed).
  std::vector<bool> free(n, false);
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    for (int j = actor.canonical_joints[c]; j >= 0; j = skeleton.parents[j]) {
      free[j] = true;
      if (j == pelvis) break;
    }
  }
  // ... and descendants of canonical joints that dominate a share of the skin.
  std::vector<int> dominated(n, 0);
  for (int j : actor.weights.DominantJoints()) ++dominated[j];
  const int min_vertices = std::max(1, static_cast<int>(skin_share * actor.mesh.num_vertices()));
  std::vector<bool> below_canonical(n, false);
  for (int j = 1; j < n; ++j) {
    const int p = skeleton.parents[j];
    below_canonical[j] = p >= 0 && (canonical_of[p] >= 0 || below_canonical[p]);
    if (below_canonical[j] && free[p] && dominated[j] >= min_vertices) free[j] = true;
  }
  // Joints above the pelvis are not free (the pelvis carries the body's orientation).
  for (int j = skeleton.parents[pelvis]; j >= 0; j = skeleton.parents[j]) free[j] = false;

  const std::vector<Rigid3d> rest = RestWorldFromJoint(skeleton);
  param.rest_rotation.resize(n);
  for (int j = 0; j < n; ++j) param.rest_rotation[j] = Quatd(rest[j].linear()).normalized();
  const std::vector<uint8_t> parts = JointBodyParts(skeleton, actor.canonical_joints);
  // The canonical joints above and below each hinge (shoulder and wrist of an elbow, hip and
  // ankle of a knee); {-1, -1} for other joints.
  using C = CanonicalJoint;
  auto hinge_ends = [&](int canonical) -> std::pair<int, int> {
    const auto ends = [&](C above, C below) {
      return std::pair{actor.canonical_joints[static_cast<int>(above)], actor.canonical_joints[static_cast<int>(below)]};
    };
    switch (static_cast<C>(canonical)) {
      case C::kLeftElbow: return ends(C::kLeftShoulder, C::kLeftWrist);
      case C::kRightElbow: return ends(C::kRightShoulder, C::kRightWrist);
      case C::kLeftKnee: return ends(C::kLeftHip, C::kLeftAnkle);
      case C::kRightKnee: return ends(C::kRightHip, C::kRightAnkle);
      default: return {-1, -1};
    }
  };
  for (int j = 0; j < n; ++j) {
    if (!free[j]) continue;
    param.block_of_joint[j] = static_cast<int>(param.free_joints.size());
    param.free_joints.push_back(j);
    const char* row = LimitRowName(j, canonical_of[j], static_cast<BodyPart>(parts[j]));
    param.limits.push_back({Row(row).lower, Row(row).upper});
    param.limit_names.push_back(row);
    Mat3d frame = Mat3d::Identity();
    const auto [parent, child] = canonical_of[j] >= 0 ? hinge_ends(canonical_of[j]) : std::pair{-1, -1};
    if (child >= 0) {
      const Vec3d d = (rest[child].translation() - rest[j].translation()).normalized();
      const bool knee = std::string(row) == "knee";
      const Vec3d a = d.cross(Vec3d(0, 0, knee ? -1.0 : 1.0));
      if (a.norm() > 1e-3 && d.allFinite()) {
        frame.col(0) = a.normalized();
        frame.col(1) = d;
        frame.col(2) = frame.col(0).cross(d).normalized();
        // The flexion limits are of the bend from a straight limb: shifted by the rest's own.
        const Vec3d u = (rest[j].translation() - rest[parent].translation()).normalized();
        const double rest_bend = RestBend(u, frame.col(1), frame.col(0));
        param.limits.back().lower.x() -= rest_bend;
        param.limits.back().upper.x() -= rest_bend;
      }
    }
    param.frames.push_back(frame);
  }
  return param;
}

std::vector<double> ParametersFromPose(const PoseParameterization& param, const Pose& pose) {
  VBC_CHECK_EQ(pose.rotations.size(), param.rest_rotation.size());
  std::vector<double> x(param.num_parameters());
  for (int i = 0; i < 3; ++i) x[i] = pose.root_translation[i];
  for (size_t k = 0; k < param.free_joints.size(); ++k) {
    const int j = param.free_joints[k];
    const Quatd& a = param.rest_rotation[j];
    const Vec3d w = param.frames[k].transpose() * AxisAngleOf(a * pose.rotations[j] * a.conjugate());
    for (int i = 0; i < 3; ++i) x[PoseParameterization::RotationOffset(static_cast<int>(k)) + i] = w[i];
  }
  return x;
}

Pose PoseFromParameters(const PoseParameterization& param, const double* x, const Pose& base) {
  VBC_CHECK_EQ(base.rotations.size(), param.rest_rotation.size());
  Pose pose = base;
  pose.root_translation = Vec3d(x[0], x[1], x[2]);
  for (size_t k = 0; k < param.free_joints.size(); ++k) {
    const int j = param.free_joints[k];
    const double* u = x + PoseParameterization::RotationOffset(static_cast<int>(k));
    const Quatd& a = param.rest_rotation[j];
    const Vec3d w = param.frames[k] * Vec3d(u[0], u[1], u[2]);
    pose.rotations[j] = (a.conjugate() * QuatOf(w) * a).normalized();
  }
  return pose;
}

void ClampToLimits(const PoseParameterization& param, std::vector<double>* x) {
  for (size_t k = 0; k < param.free_joints.size(); ++k) {
    double* w = x->data() + PoseParameterization::RotationOffset(static_cast<int>(k));
    for (int i = 0; i < 3; ++i) w[i] = std::clamp(w[i], param.limits[k].lower[i], param.limits[k].upper[i]);
  }
}

int CountLimitViolations(const PoseParameterization& param, const Pose& pose, double slack) {
  const std::vector<double> x = ParametersFromPose(param, pose);
  int violations = 0;
  for (size_t k = 0; k < param.free_joints.size(); ++k) {
    const double* w = x.data() + PoseParameterization::RotationOffset(static_cast<int>(k));
    if (!param.limits[k].Contains(Vec3d(w[0], w[1], w[2]), slack)) ++violations;
  }
  return violations;
}

}  // namespace vbc
