#include "vbc/motion/bvh_export.h"

#include <fmt/format.h>

#include <cmath>

#include "vbc/util/atomic_file.h"

namespace vbc {

namespace {

// Euler angles (degrees) for BVH order ZXY: R = Rz(a) * Rx(b) * Ry(c).
Vec3d EulerZxyDegrees(const Quatd& q) {
  const Mat3d r = q.normalized().toRotationMatrix();
  // R = Rz Rx Ry: r(2,1) = sin(b).
  const double sb = std::clamp(r(2, 1), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1 - 1e-9) {
    a = std::atan2(-r(0, 1), r(1, 1));
    c = std::atan2(-r(2, 0), r(2, 2));
  } else {  // gimbal lock: fold everything into z
    a = std::atan2(r(1, 0), r(0, 0));
    c = 0;
  }
  return Vec3d(a, b, c) * 180.0 / M_PI;
}

void WriteJoint(const Motion& m, const std::vector<std::vector<int>>& children, int j, int depth,
                std::string* out) {
  const std::string pad(2 * depth, ' ');
  const Vec3d& o = m.skeleton.rest_offsets[j];
  *out += fmt::format("{}{} {}\n{}{{\n", pad, j == 0 ? "ROOT" : "JOINT", m.skeleton.joint_names[j], pad);
  *out += fmt::format("{}  OFFSET {:.6f} {:.6f} {:.6f}\n", pad, j == 0 ? 0.0 : o.x(), j == 0 ? 0.0 : o.y(), j == 0 ? 0.0 : o.z());
  *out += j == 0 ? fmt::format("{}  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n", pad)
                 : fmt::format("{}  CHANNELS 3 Zrotation Xrotation Yrotation\n", pad);
  for (int c : children[j]) WriteJoint(m, children, c, depth + 1, out);
  if (children[j].empty()) {
    Vec3d end = m.end_sites.size() == static_cast<size_t>(m.skeleton.num_joints()) ? m.end_sites[j] : Vec3d::Zero();
    if (end.norm() == 0) end = 0.3 * (j == 0 ? Vec3d(0, 0.1, 0) : o);
    *out += fmt::format("{}  End Site\n{}  {{\n{}    OFFSET {:.6f} {:.6f} {:.6f}\n{}  }}\n", pad, pad, pad,
                        end.x(), end.y(), end.z(), pad);
  }
  *out += pad + "}\n";
}

void CollectOrder(const std::vector<std::vector<int>>& children, int j, std::vector<int>* order) {
  order->push_back(j);
  for (int c : children[j]) CollectOrder(children, c, order);
}

}  // namespace

std::string MotionToBvh(const Motion& motion) {
  const auto children = motion.skeleton.Children();
  std::string out = "HIERARCHY\n";
  WriteJoint(motion, children, 0, 0, &out);
  std::vector<int> order;
  CollectOrder(children, 0, &order);
  out += fmt::format("MOTION\nFrames: {}\nFrame Time: {:.8f}\n", motion.num_frames(), 1.0 / motion.fps);
  for (const Pose& pose : motion.frames) {
    std::string line = fmt::format("{:.6f} {:.6f} {:.6f}", pose.root_translation.x(), pose.root_translation.y(),
                                   pose.root_translation.z());
    for (int j : order) {
      const Vec3d e = EulerZxyDegrees(motion.skeleton.rest_rotations[j] * pose.rotations[j]);
      line += fmt::format(" {:.6f} {:.6f} {:.6f}", e.x(), e.y(), e.z());
    }
    out += line + "\n";
  }
  return out;
}

void WriteBvh(const std::filesystem::path& path, const Motion& motion) {
  WriteBytesAtomically(path, MotionToBvh(motion));
}

}  // namespace vbc
