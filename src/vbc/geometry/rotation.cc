#include "vbc/geometry/rotation.h"

#include <Eigen/SVD>
#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

Quatd QuatFromEulerDegrees(const std::string& axis_order, const Vec3d& angles_deg) {
  VBC_CHECK_EQ(axis_order.size(), size_t{3});
  Quatd q = Quatd::Identity();
  for (int i = 0; i < 3; ++i) {
    Vec3d axis = Vec3d::Zero();
    const char c = axis_order[i];
    if (c == 'X' || c == 'x') axis.x() = 1;
    else if (c == 'Y' || c == 'y') axis.y() = 1;
    else if (c == 'Z' || c == 'z') axis.z() = 1;
    else throw LogicError("bad axis in Euler order " + axis_order);
    q = q * Quatd(Eigen::AngleAxisd(angles_deg[i] * M_PI / 180.0, axis));
  }
  return q.normalized();
}

Quatd Slerp(const Quatd& a, const Quatd& b, double t) {
  Quatd bb = b;
  if (a.dot(b) < 0) bb.coeffs() = -b.coeffs();
  return a.slerp(t, bb).normalized();
}

Quatd RotationBetween(const Vec3d& from, const Vec3d& to) {
  return Quatd::FromTwoVectors(from, to).normalized();
}

Quatd BestRotation(const std::vector<Vec3d>& from, const std::vector<Vec3d>& to,
                   const std::vector<double>& weights) {
  VBC_CHECK_EQ(from.size(), to.size());
  if (from.empty()) return Quatd::Identity();
  if (from.size() == 1) return RotationBetween(from[0], to[0]);
  Mat3d h = Mat3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    h += w * from[i] * to[i].transpose();
  }
  Eigen::JacobiSVD<Mat3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d d = Mat3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) d(2, 2) = -1;
  const Mat3d r = svd.matrixV() * d * svd.matrixU().transpose();
  return Quatd(r).normalized();
}

double RotationAngle(const Quatd& q) {
  const double w = std::min(1.0, std::abs(q.normalized().w()));
  return 2.0 * std::acos(w);
}

}  // namespace vbc
