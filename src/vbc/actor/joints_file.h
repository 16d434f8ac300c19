// Joints files: a skeleton placed on an unrigged mesh, in JSON.
//
//   {"convention": "cmu_mb", "joints": [
//      {"name": "Hips", "parent": "", "head": [x, y, z]},
//      {"name": "LeftUpLeg", "parent": "Hips", "head": [...], "tail": [...]}, ...]}
// Positions are world rest positions in metres. Rest rotations are identity (joint axes = world
// axes), as for the shared CC0 actors. "tail" (optional) ends the bone of a joint without children.
// Parents must be listed before their children.
#pragma once

#include <filesystem>
#include <vector>

#include "vbc/body/skeleton.h"

namespace vbc {

struct JointsFile {
  Skeleton skeleton;
  std::vector<Vec3d> heads_in_world;
  std::vector<Vec3d> tails_in_world;  // NaN where the file gives no tail
  std::string convention;
};

// Throws InputError naming the file and the joint for: missing fields, unknown or later-listed
// parents, duplicate names, NaN, more than one root.
JointsFile ReadJointsFile(const std::filesystem::path& path);

}  // namespace vbc
