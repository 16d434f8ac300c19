// The actor as the tracker sees it: forward kinematics and linear blend skinning of a parameter
// vector (pose_parameters.h), with analytic Jacobians of skinned vertices and joints.
//
// For a free joint k with parameters u_k (axis-angle w_k = H_k u_k), a change du moves every point
// p that joint k carries by
//   dp = (a_k * du) x (p - c_k),   a_k = F_k R(w_k) J_r(w_k) H_k,
// where c_k is the joint's origin, F_k the rest-aligned frame it rotates in (its parent's world
// rotation times rest_rotation_k A_k^-1) and J_r the right Jacobian of SO(3). A skinned vertex
// p = sum_i w_i M_i x moves by the weighted sum over the influences joint k carries; the root
// translation moves every point one to one. The test JacobiansMatchFiniteDifferences holds this to
// central differences.
#pragma once

#include <array>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/tracking/pose_parameters.h"

namespace vbc {

// The skeleton posed by one parameter vector.
struct ModelState {
  std::vector<Rigid3d> world_from_joint;   // per skeleton joint
  std::vector<Eigen::Matrix<double, 3, 4>> skinning;  // world_from_joint * joint_from_world(rest)
  std::vector<Eigen::Matrix3d> axes;       // per free joint: a_k (columns = d/dw_x, d/dw_y, d/dw_z)
  std::vector<Vec3d> centers;              // per free joint: c_k
};

class ArticulatedModel {
 public:
  ArticulatedModel(const Actor& actor, const PoseParameterization& param);

  const Actor& actor() const { return *actor_; }
  const PoseParameterization& parameterization() const { return *param_; }
  int num_parameters() const { return param_->num_parameters(); }
  int num_vertices() const { return actor_->mesh.num_vertices(); }

  // Poses the skeleton: free joints from `x`, the other joints from `base`.
  void Evaluate(const double* x, const Pose& base, ModelState* state) const;

  // Skinned position of vertex `v`; with `jacobian` (3 x num_parameters, row-major) its derivative.
  Vec3d Vertex(const ModelState& state, int v, double* jacobian = nullptr) const;
  // World position of skeleton joint `joint`, and its derivative.
  Vec3d Joint(const ModelState& state, int joint, double* jacobian = nullptr) const;

 private:
  const Actor* actor_;
  const PoseParameterization* param_;
  std::vector<Eigen::Matrix3d> rest_rotation_inv_;  // A_j^-1 per joint
  std::vector<Eigen::Matrix3d> rest_local_;         // rest_rotation_j per joint
  std::vector<Rigid3d> joint_from_world_rest_;      // per joint
  // Per skeleton joint: the free blocks that carry it (itself included), nearest first.
  std::vector<std::vector<int>> carriers_;
};

}  // namespace vbc
