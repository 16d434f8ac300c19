// The tracker's pose parameters (paper §4: the skeleton's pose, root translation plus joint
// rotations within joint limits).
//
// Layout of a parameter vector: [root translation (3, metres), then per free joint an axis-angle
// rotation (3, radians)]. A free joint's axis-angle w is expressed in the joint's *rest-aligned*
// frame: the frame that moves with the joint's parent and coincides with the world axes when the
// actor stands in its rest pose (X = the actor's left, Y = up, Z = forward). So the stored pose
// rotation of joint j is  q_j = A_j^-1 * R(w) * A_j,  with A_j the joint's world rotation at rest,
// and joint limits read the same on every rig: a knee bends about +X (w_x > 0), a hip flexes
// forward with w_x < 0, a spine bends forward with w_x > 0.
//
// Hinges (elbows, knees) take their axis-angle in a frame of their own, H = [a, d, a x d]: d the
// bone below the joint at rest, a = d x forward for an elbow (it bends the forearm forward) and
// d x backward for a knee, so that u = H^T w reads (flexion, twist, sideways bend) and limits
// make a hinge of it; its flexion limits are of the bend from a straight limb (the rest pose's
// own bend, 0.65-0.81 rad on the rigs at hand, taken off). Other joints have H = I.
//
// Free joints are the 16 canonical joints, their ancestors, and the descendants of canonical
// joints that carry a share of the skin (toes, fingers' roots); every other joint keeps the
// rotation of the base pose it is given.
#pragma once

#include <string>
#include <vector>

#include "vbc/body/actor.h"

namespace vbc {

// Per free joint, bounds on the three rest-aligned axis-angle components (radians).
struct JointLimits {
  Vec3d lower = Vec3d::Constant(-10);
  Vec3d upper = Vec3d::Constant(10);
  bool Contains(const Vec3d& w, double slack = 0) const {
    return (w.array() >= lower.array() - slack).all() && (w.array() <= upper.array() + slack).all();
  }
};

struct PoseParameterization {
  std::vector<int> free_joints;       // skeleton joints the tracker rotates, parents first
  std::vector<int> block_of_joint;    // per skeleton joint: index into free_joints, or -1
  std::vector<Quatd> rest_rotation;   // per skeleton joint: A_j, its world rotation at rest
  std::vector<JointLimits> limits;    // per free joint, on u = H^T w
  std::vector<Mat3d> frames;          // per free joint: H (identity but for hinges)
  std::vector<std::string> limit_names;  // per free joint: which limit row it uses ("knee", ...)

  int num_parameters() const { return 3 + 3 * static_cast<int>(free_joints.size()); }
  // Offset of free joint k's axis-angle in the parameter vector.
  static int RotationOffset(int k) { return 3 + 3 * k; }
};

// Free joints and joint limits of an actor. `skin_share` = the share of vertices a non-canonical
// descendant of a canonical joint must dominate to be free; in (0, 1].
PoseParameterization MakePoseParameterization(const Actor& actor, double skin_share = 0.01);

// Parameters of `pose` (free joints only).
std::vector<double> ParametersFromPose(const PoseParameterization& param, const Pose& pose);

// The pose with `parameters` on the free joints and `base`'s rotations on the others.
Pose PoseFromParameters(const PoseParameterization& param, const double* parameters,
                        const Pose& base);

// Clamps every free joint's rotation into its limits (after an initialization that ignored them).
void ClampToLimits(const PoseParameterization& param, std::vector<double>* parameters);

// Number of free joints of `pose` outside their limits by more than `slack` radians.
int CountLimitViolations(const PoseParameterization& param, const Pose& pose, double slack = 0);

}  // namespace vbc
