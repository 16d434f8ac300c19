// Pinhole camera with OpenCV's distortion model (k1 k2 p1 p2 k3).
//
// Conventions: camera frame +X right, +Y down, +Z forward (OpenCV). x_cam = cam_from_world * X.
// Pixel coordinates: (0,0) is the centre of the top-left pixel; u to the right, v down.
// Distortion as cv::projectPoints with 5 coefficients:
//   x' = x/z, y' = y/z, r^2 = x'^2 + y'^2
//   x'' = x'(1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x'y' + p2 (r^2 + 2x'^2)
//   y'' = y'(1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2y'^2) + 2 p2 x'y'
//   u = fx x'' + cx, v = fy y'' + cy
#pragma once

#include <array>
#include <string>

#include "vbc/geometry/types.h"

namespace vbc {

struct Camera {
  std::string name;
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 5> dist = {0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  Rigid3d cam_from_world = Rigid3d::Identity();

  Mat3d K() const;
  Vec3d CenterInWorld() const { return cam_from_world.inverse().translation(); }
  // Unit viewing direction (+Z of the camera) in world coordinates.
  Vec3d ForwardInWorld() const { return cam_from_world.linear().transpose().col(2); }
  bool HasDistortion() const;

  // Projects a world point; returns false when it is behind the camera (z <= 1e-9).
  bool Project(const Vec3d& point_in_world, Vec2d* pixel, double* depth = nullptr) const;
  // Pinhole projection of a camera-frame point, ignoring distortion (used by the rasterizer,
  // which renders undistorted images).
  Vec2d ProjectUndistortedCam(const Vec3d& point_in_cam) const;
  // Applies / removes distortion on normalized image coordinates (x/z, y/z).
  Vec2d Distort(const Vec2d& normalized) const;
  Vec2d Undistort(const Vec2d& distorted_normalized) const;  // iterative inverse
  // Ray through a pixel: unit direction in world coordinates; the origin is CenterInWorld().
  Vec3d UnprojectDirection(const Vec2d& pixel) const;
  // The world point at `depth` (camera z) along the ray through `pixel`.
  Vec3d Unproject(const Vec2d& pixel, double depth) const;

  // Throws InputError naming the camera and the bad field (size, focal length, NaN, non-rotation).
  void Check(const std::string& source) const;
};

// Camera at `eye` looking at `target`, with world `up` projecting upward in the image.
// Focal length from the vertical field of view in degrees; principal point at the image centre.
Camera LookAtCamera(const std::string& name, const Vec3d& eye, const Vec3d& target,
                    const Vec3d& up, double vertical_fov_deg, int width, int height);

// Resizes the image to width x height (both > 0) keeping the field of view: focal lengths and the
// principal point scale with the image (pixel-centre convention, so (cx + 0.5) scales).
void ScaleCameraImage(int width, int height, Camera* camera);

// Vertical field of view in degrees from fy and height.
double VerticalFovDeg(const Camera& camera);

}  // namespace vbc
