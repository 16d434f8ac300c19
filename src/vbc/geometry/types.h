// Common geometric types and conventions.
//
// Conventions (everywhere in vbc):
//  - World: metres, right-handed, +Y up; an actor in its rest pose faces +Z, its left is +X,
//    its feet rest on y = 0.
//  - Transforms are named target_from_source: p_in_world = world_from_joint * p_in_joint.
//  - Cameras follow OpenCV: +X right, +Y down, +Z forward; pixel (0,0) is the centre of the
//    top-left pixel.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace vbc {

using Vec2f = Eigen::Vector2f;
using Vec3f = Eigen::Vector3f;
using Vec4f = Eigen::Vector4f;
using Vec2d = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;
using Vec3i = Eigen::Vector3i;
using Mat3d = Eigen::Matrix3d;
using Mat4d = Eigen::Matrix4d;
using Mat3f = Eigen::Matrix3f;
using Quatd = Eigen::Quaterniond;
using Rigid3d = Eigen::Isometry3d;  // rotation + translation
using Affine3f = Eigen::Affine3f;

struct AlignedBox3 {
  Vec3d min = Vec3d::Constant(1e30);
  Vec3d max = Vec3d::Constant(-1e30);
  void Extend(const Vec3d& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  bool Empty() const { return (max.array() < min.array()).any(); }
  Vec3d Center() const { return 0.5 * (min + max); }
  Vec3d Size() const { return max - min; }
};

}  // namespace vbc
