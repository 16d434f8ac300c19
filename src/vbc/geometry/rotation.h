// Rotation helpers: Euler angles in BVH channel order, slerp, vector alignment, Kabsch.
#pragma once

#include <string>
#include <vector>

#include "vbc/geometry/types.h"

namespace vbc {

// Rotation from Euler angles in degrees applied in the listed axis order, as BVH defines it:
// for order "ZXY" with angles (a, b, c) the rotation is Rz(a) * Rx(b) * Ry(c).
Quatd QuatFromEulerDegrees(const std::string& axis_order, const Vec3d& angles_deg);

// Shortest-arc slerp; t in [0, 1].
Quatd Slerp(const Quatd& a, const Quatd& b, double t);

// Minimal rotation taking direction `from` onto direction `to` (both non-zero).
Quatd RotationBetween(const Vec3d& from, const Vec3d& to);

// Rotation R minimizing sum_i w_i |R from_i - to_i|^2 (Kabsch, det = +1). With one pair it is
// RotationBetween; with none, identity.
Quatd BestRotation(const std::vector<Vec3d>& from, const std::vector<Vec3d>& to,
                   const std::vector<double>& weights = {});

// Angle of a rotation in radians, in [0, pi].
double RotationAngle(const Quatd& q);

}  // namespace vbc
