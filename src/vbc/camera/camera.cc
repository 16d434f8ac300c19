#include "vbc/camera/camera.h"

#include <cmath>

#include "vbc/util/exception.h"
#include "vbc/util/limits.h"

namespace vbc {

Mat3d Camera::K() const {
  Mat3d k;
  k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool Camera::HasDistortion() const {
  for (double d : dist) {
    if (d != 0) return true;
  }
  return false;
}

Vec2d Camera::Distort(const Vec2d& n) const {
  const double x = n.x(), y = n.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));
  return Vec2d(x * radial + 2 * dist[2] * x * y + dist[3] * (r2 + 2 * x * x),
               y * radial + dist[2] * (r2 + 2 * y * y) + 2 * dist[3] * x * y);
}

Vec2d Camera::Undistort(const Vec2d& d) const {
  if (!HasDistortion()) return d;
  // Newton iterations on Distort(x) = d with a numeric Jacobian; converges in a few steps for
  // realistic lenses, falls back to the fixed-point estimate otherwise.
  Vec2d x = d;
  for (int it = 0; it < 20; ++it) {
    const Vec2d f = Distort(x) - d;
    if (f.squaredNorm() < 1e-24) break;
    const double h = 1e-7;
    Eigen::Matrix2d j;
    j.col(0) = (Distort(x + Vec2d(h, 0)) - Distort(x - Vec2d(h, 0))) / (2 * h);
    j.col(1) = (Distort(x + Vec2d(0, h)) - Distort(x - Vec2d(0, h))) / (2 * h);
    const double det = j.determinant();
    if (std::abs(det) < 1e-12) break;
    x -= j.inverse() * f;
  }
  return x;
}

Vec2d Camera::ProjectUndistortedCam(const Vec3d& p) const {
  return Vec2d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
}

bool Camera::Project(const Vec3d& point_in_world, Vec2d* pixel, double* depth) const {
  const Vec3d p = cam_from_world * point_in_world;
  if (depth) *depth = p.z();
  if (!(p.z() > 1e-9)) return false;
  const Vec2d d = Distort(Vec2d(p.x() / p.z(), p.y() / p.z()));
  *pixel = Vec2d(fx * d.x() + cx, fy * d.y() + cy);
  return true;
}

Vec3d Camera::UnprojectDirection(const Vec2d& pixel) const {
  const Vec2d n = Undistort(Vec2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy));
  return (cam_from_world.linear().transpose() * Vec3d(n.x(), n.y(), 1.0)).normalized();
}

Vec3d Camera::Unproject(const Vec2d& pixel, double depth) const {
  const Vec2d n = Undistort(Vec2d((pixel.x() - cx) / fx, (pixel.y() - cy) / fy));
  return cam_from_world.inverse() * Vec3d(n.x() * depth, n.y() * depth, depth);
}

void Camera::Check(const std::string& source) const {
  const std::string where = "camera '" + name + "'";
  CheckImageSize(source, where, width, height);
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    throw InputError(source, where, fmt::format("focal length ({}, {}) must be positive", fx, fy));
  if (!std::isfinite(cx) || !std::isfinite(cy))
    throw InputError(source, where, "principal point is not finite");
  for (double d : dist)
    if (!std::isfinite(d)) throw InputError(source, where, "distortion coefficient is not finite");
  const Mat3d r = cam_from_world.linear();
  if (!r.allFinite() || !cam_from_world.translation().allFinite())
    throw InputError(source, where, "extrinsics contain NaN or infinity");
  if ((r * r.transpose() - Mat3d::Identity()).norm() > 1e-4 || r.determinant() < 0)
    throw InputError(source, where, "R is not a rotation matrix (orthonormal, det +1)");
}

Camera LookAtCamera(const std::string& name, const Vec3d& eye, const Vec3d& target,
                    const Vec3d& up, double vertical_fov_deg, int width, int height) {
  const Vec3d forward = (target - eye).normalized();
  Vec3d right = forward.cross(up);
  if (right.norm() < 1e-9) right = forward.cross(Vec3d::UnitZ());  // looking straight up/down
  right.normalize();
  const Vec3d down = forward.cross(right);
  Mat3d world_from_cam_rot;
  world_from_cam_rot.col(0) = right;
  world_from_cam_rot.col(1) = down;
  world_from_cam_rot.col(2) = forward;
  Camera cam;
  cam.name = name;
  cam.width = width;
  cam.height = height;
  cam.fy = 0.5 * height / std::tan(0.5 * vertical_fov_deg * M_PI / 180.0);
  cam.fx = cam.fy;
  cam.cx = 0.5 * (width - 1);
  cam.cy = 0.5 * (height - 1);
  cam.cam_from_world.linear() = world_from_cam_rot.transpose();
  cam.cam_from_world.translation() = -(world_from_cam_rot.transpose() * eye);
  return cam;
}

void ScaleCameraImage(int width, int height, Camera* camera) {
  VBC_CHECK(width > 0 && height > 0);
  const double sx = static_cast<double>(width) / camera->width;
  const double sy = static_cast<double>(height) / camera->height;
  camera->fx *= sx;
  camera->fy *= sy;
  camera->cx = (camera->cx + 0.5) * sx - 0.5;
  camera->cy = (camera->cy + 0.5) * sy - 0.5;
  camera->width = width;
  camera->height = height;
}

double VerticalFovDeg(const Camera& camera) {
  return 2.0 * std::atan(0.5 * camera.height / camera.fy) * 180.0 / M_PI;
}

}  // namespace vbc
