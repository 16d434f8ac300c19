#include "vbc/tracking/articulated_model.h"

#include <cmath>

#include <Eigen/Geometry>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

Eigen::Matrix3d Hat(const Vec3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

Eigen::Matrix3d RotationOf(const Vec3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Eigen::Matrix3d::Identity() + Hat(w);
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

// Right Jacobian of SO(3): exp(w + d) ~ exp(w) exp(J_r(w) d).
Eigen::Matrix3d RightJacobian(const Vec3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d h = Hat(w);
  if (t < 1e-6) return Eigen::Matrix3d::Identity() - 0.5 * h + h * h / 6.0;
  return Eigen::Matrix3d::Identity() - (1 - std::cos(t)) / (t * t) * h +
         (t - std::sin(t)) / (t * t * t) * h * h;
}

}  // namespace

ArticulatedModel::ArticulatedModel(const Actor& actor, const PoseParameterization& param)
    : actor_(&actor), param_(&param) {
  const Skeleton& skeleton = actor.skeleton;
  const int n = skeleton.num_joints();
  VBC_CHECK_EQ(static_cast<int>(param.block_of_joint.size()), n);
  rest_rotation_inv_.resize(n);
  rest_local_.resize(n);
  for (int j = 0; j < n; ++j) {
    rest_rotation_inv_[j] = param.rest_rotation[j].conjugate().toRotationMatrix();
    rest_local_[j] = skeleton.rest_rotations[j].normalized().toRotationMatrix();
  }
  const std::vector<Rigid3d> rest = RestWorldFromJoint(skeleton);
  joint_from_world_rest_.resize(n);
  for (int j = 0; j < n; ++j) joint_from_world_rest_[j] = rest[j].inverse();
  carriers_.resize(n);
  for (int j = 0; j < n; ++j) {
    for (int a = j; a >= 0; a = skeleton.parents[a]) {
      if (param.block_of_joint[a] >= 0) carriers_[j].push_back(param.block_of_joint[a]);
    }
  }
}

void ArticulatedModel::Evaluate(const double* x, const Pose& base, ModelState* state) const {
  const Skeleton& skeleton = actor_->skeleton;
  const int n = skeleton.num_joints();
  VBC_CHECK_EQ(static_cast<int>(base.rotations.size()), n);
  const int num_free = static_cast<int>(param_->free_joints.size());
  state->world_from_joint.resize(n);
  state->skinning.resize(n);
  state->axes.resize(num_free);
  state->centers.resize(num_free);
  for (int j = 0; j < n; ++j) {
    const int p = skeleton.parents[j];
    const Eigen::Matrix3d parent_rotation = p < 0 ? Eigen::Matrix3d::Identity().eval()
                                                  : Eigen::Matrix3d(state->world_from_joint[p].linear());
    const Vec3d origin = p < 0 ? Vec3d(x[0], x[1], x[2])
                               : state->world_from_joint[p] * skeleton.rest_offsets[j];
    Eigen::Matrix3d rotation;
    const int k = param_->block_of_joint[j];
    if (k >= 0) {
      const Vec3d w = param_->frames[k] * Eigen::Map<const Vec3d>(x + PoseParameterization::RotationOffset(k));
      // frame = parent * rest_rotation_j * A_j^-1 (rest-aligned), then R(w) A_j.
      const Eigen::Matrix3d frame = parent_rotation * rest_local_[j] * rest_rotation_inv_[j];
      const Eigen::Matrix3d r = RotationOf(w);
      rotation = frame * r * param_->rest_rotation[j].toRotationMatrix();
      state->axes[k] = frame * r * RightJacobian(w) * param_->frames[k];
      state->centers[k] = origin;
    } else {
      rotation = parent_rotation * rest_local_[j] * base.rotations[j].normalized().toRotationMatrix();
    }
    Rigid3d& world = state->world_from_joint[j];
    world.setIdentity();
    world.linear() = rotation;
    world.translation() = origin;
    state->skinning[j] = (world * joint_from_world_rest_[j]).matrix().topRows<3>();
  }
}

Vec3d ArticulatedModel::Vertex(const ModelState& state, int v, double* jacobian) const {
  const auto& joints = actor_->weights.joints[v];
  const auto& weights = actor_->weights.weights[v];
  const Vec3d rest = actor_->mesh.positions[v].cast<double>();
  Vec3d p = Vec3d::Zero();
  std::array<Vec3d, kMaxInfluences> moved;
  for (int i = 0; i < kMaxInfluences; ++i) {
    if (weights[i] == 0) continue;
    moved[i] = state.skinning[joints[i]] * rest.homogeneous();
    p += weights[i] * moved[i];
  }
  if (jacobian == nullptr) return p;
  const int np = num_parameters();
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> jac(jacobian, 3, np);
  jac.setZero();
  jac.leftCols<3>().setIdentity();
  // Per free block: the weighted sum of the influences it carries.
  thread_local std::vector<Vec3d> sum;
  thread_local std::vector<double> mass;
  thread_local std::vector<int> touched;
  const int num_free = static_cast<int>(param_->free_joints.size());
  if (static_cast<int>(sum.size()) < num_free) {
    sum.assign(num_free, Vec3d::Zero());
    mass.assign(num_free, 0.0);
  }
  touched.clear();
  for (int i = 0; i < kMaxInfluences; ++i) {
    if (weights[i] == 0) continue;
    for (int k : carriers_[joints[i]]) {
      if (mass[k] == 0) touched.push_back(k);
      sum[k] += weights[i] * moved[i];
      mass[k] += weights[i];
    }
  }
  for (int k : touched) {
    const Vec3d lever = sum[k] - mass[k] * state.centers[k];
    // d/dw = a_k column x lever = -Hat(lever) * a_k.
    jac.block<3, 3>(0, PoseParameterization::RotationOffset(k)) = -Hat(lever) * state.axes[k];
    sum[k].setZero();
    mass[k] = 0;
  }
  return p;
}

Vec3d ArticulatedModel::Joint(const ModelState& state, int joint, double* jacobian) const {
  const Vec3d p = state.world_from_joint[joint].translation();
  if (jacobian == nullptr) return p;
  const int np = num_parameters();
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> jac(jacobian, 3, np);
  jac.setZero();
  jac.leftCols<3>().setIdentity();
  for (int k : carriers_[joint]) {
    if (param_->free_joints[k] == joint) continue;  // its own rotation does not move its origin
    jac.block<3, 3>(0, PoseParameterization::RotationOffset(k)) =
        -Hat(p - state.centers[k]) * state.axes[k];
  }
  return p;
}

}  // namespace vbc
