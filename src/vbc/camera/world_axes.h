// A calibration's world axes against vbc's (+Y up, floor y = 0): which world direction is up,
// detected from the cameras (each camera's image "up", -Y of its frame, points roughly up in the
// world for a studio's upright cameras) or given, and the rotation that makes it +Y.
#pragma once

#include <string>
#include <vector>

#include "vbc/camera/camera.h"

namespace vbc {

// "+x", "-x", "+y", "-y", "+z", "-z" -> the unit axis; InputError naming `what` otherwise.
Vec3d AxisFromName(const std::string& name, const std::string& what);
// The signed axis name of the world axis nearest `direction`.
std::string NearestAxisName(const Vec3d& direction);

struct UpAxisEstimate {
  std::string axis;        // e.g. "+z"
  Vec3d mean_up;           // the cameras' mean image-up direction in the world (not normalized)
  double agreement = 0;    // |mean of the unit image-up vectors|, in [0, 1]; 1 = all agree
};
// The world axis the cameras' image-up directions agree on. InputError when there are no cameras.
UpAxisEstimate DetectUpAxis(const std::vector<Camera>& cameras);

// The rotation (new world from old) turning `up` onto +Y, about the axis perpendicular to both
// (a half turn about +X when `up` is -Y). The identity when `up` is +Y.
Mat3d YUpFromWorld(const Vec3d& up);

// Re-expresses the cameras in the world X' = new_from_old * X (same images, same projections).
void RotateWorld(const Mat3d& new_from_old, std::vector<Camera>* cameras);

}  // namespace vbc
