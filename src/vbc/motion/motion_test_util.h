// Test helpers for the motion stage: temp files and a synthetic A-pose actor with cmu_mb names.
#pragma once

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>

#include "vbc/body/actor.h"
#include "vbc/util/test_paths.h"

namespace vbc::testing {

inline std::filesystem::path WriteTempFile(const std::string& dir, const std::string& name,
                                           const std::string& text) {
  const std::filesystem::path path = TempDir(dir) / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// A 1.7 m actor in an A-pose (arms 45 degrees down), facing +Z, left = +X, rest feet on y = 0
// (ankles at 0.08 m, toes at 0.02 m), with the 31 cmu_mb joint names (actors spell
// LeftHandFinger1). Joint frames get seeded random rest rotations so that nothing may rely on
// identity joint frames. Skeleton only: retargeting needs no mesh.
inline Actor SyntheticCmuActor(unsigned seed = 7) {
  struct J {
    const char* name;
    const char* parent;
    Vec3d p;
  };
  const double c = std::sqrt(0.5);
  const Vec3d arm(0.18, 1.42, 0), fore = arm + 0.28 * Vec3d(c, -c, 0), hand = fore + 0.25 * Vec3d(c, -c, 0);
  std::vector<J> left = {
      {"LHipJoint", "Hips", {0.05, 0.93, 0}},
      {"LeftUpLeg", "LHipJoint", {0.09, 0.90, 0}},
      {"LeftLeg", "LeftUpLeg", {0.10, 0.50, 0.01}},
      {"LeftFoot", "LeftLeg", {0.10, 0.08, -0.02}},
      {"LeftToeBase", "LeftFoot", {0.10, 0.02, 0.12}},
      {"LeftShoulder", "Spine1", {0.03, 1.42, 0}},
      {"LeftArm", "LeftShoulder", arm},
      {"LeftForeArm", "LeftArm", fore},
      {"LeftHand", "LeftForeArm", hand},
      {"LeftFingerBase", "LeftHand", hand + 0.05 * Vec3d(c, -c, 0)},
      {"LeftHandFinger1", "LeftFingerBase", hand + 0.10 * Vec3d(c, -c, 0)},
      {"LThumb", "LeftHand", hand + Vec3d(0.02, -0.02, 0.03)},
  };
  std::vector<J> joints = {{"Hips", "", {0, 0.95, 0}},        {"LowerBack", "Hips", {0, 1.0, 0}},
                           {"Spine", "LowerBack", {0, 1.12, 0}}, {"Spine1", "Spine", {0, 1.25, 0}},
                           {"Neck", "Spine1", {0, 1.45, 0}},     {"Neck1", "Neck", {0, 1.52, 0}},
                           {"Head", "Neck1", {0, 1.6, 0.02}}};
  auto mirror = [](std::string s) {
    if (s.rfind("Left", 0) == 0) return "Right" + s.substr(4);
    if (s.rfind("L", 0) == 0 && s != "LowerBack") return "R" + s.substr(1);
    return s;
  };
  std::vector<std::pair<std::string, std::pair<std::string, Vec3d>>> all;
  for (const J& j : joints) all.push_back({j.name, {j.parent, j.p}});
  for (const J& j : left) all.push_back({j.name, {j.parent, j.p}});
  for (const J& j : left) {
    all.push_back({mirror(j.name), {mirror(j.parent), Vec3d(-j.p.x(), j.p.y(), j.p.z())}});
  }
  // Parents first: insert in an order where each parent precedes its children.
  Actor actor;
  actor.name = "synthetic_cmu_actor";
  actor.joint_convention = "cmu_mb";
  Skeleton& s = actor.skeleton;
  std::map<std::string, int> index;
  std::vector<Vec3d> world_p;
  std::vector<Quatd> world_r;
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  while (index.size() < all.size()) {
    for (const auto& [name, pp] : all) {
      if (index.count(name) || (!pp.first.empty() && !index.count(pp.first))) continue;
      const int j = s.num_joints();
      index[name] = j;
      const int parent = pp.first.empty() ? -1 : index.at(pp.first);
      const Quatd r = Quatd(g(rng), g(rng), g(rng), g(rng)).normalized();
      s.joint_names.push_back(name);
      s.parents.push_back(parent);
      if (parent < 0) {
        s.rest_offsets.push_back(pp.second);
        s.rest_rotations.push_back(r);
      } else {
        s.rest_offsets.push_back(world_r[parent].inverse() * (pp.second - world_p[parent]));
        s.rest_rotations.push_back(world_r[parent].inverse() * r);
      }
      world_p.push_back(pp.second);
      world_r.push_back(r);
    }
  }
  s.Validate();
  return actor;
}

}  // namespace vbc::testing
