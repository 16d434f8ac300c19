// A motion clip: a skeleton and one pose per frame at a fixed frame rate.
//
// Conventions: lengths stay in the file's units (CMU BVH: about 0.0564 m per unit; `unit_hint_m`
// records it when known) and the world is +Y up (the importer converts other up axes). Frame i is
// at time i / fps seconds; a clip of n frames lasts (n - 1) / fps seconds (first to last frame).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/skeleton.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct Motion {
  std::string source;         // file the clip came from (for messages), or a description
  std::string format;         // "bvh", "fbx", "gltf", or "" for clips built in code
  Skeleton skeleton;          // rest offsets in file units
  std::vector<Pose> frames;   // one pose per frame, root translation in file units
  double fps = 30.0;          // frames per second, > 0
  // Per joint: the tail (BVH "End Site", Blender "_end" leaf) in the joint's frame, or empty
  // (all zero) when the file has none. Sized num_joints() or empty.
  std::vector<Vec3d> end_sites;
  double unit_hint_m = 0.0;   // metres per file unit when known (CMU BVH 0.0564), 0 = unknown
  std::string up_axis = "Y";  // the file's up axis before conversion to +Y ("Y", "Z", "-Z", ...)
  std::vector<std::string> notes;  // import remarks (dropped channels, assumptions)

  int num_frames() const { return static_cast<int>(frames.size()); }
  // Seconds from the first to the last frame.
  double duration_s() const { return frames.size() < 2 ? 0.0 : (frames.size() - 1) / fps; }
};

// world_from_joint and joint origins at a frame (0 <= frame < num_frames()).
std::vector<Rigid3d> WorldFromJointAtFrame(const Motion& motion, int frame);
std::vector<Vec3d> JointPositionsAtFrame(const Motion& motion, int frame);

// Throws LogicError unless skeleton, frames and end sites agree in size and fps > 0.
void ValidateMotion(const Motion& motion);

// Facts for `vbc motion info`: source, format, fps, frames, duration, joints (name, parent,
// offset), detected joint convention ("" when none knows every joint), unit hint, up axis, notes,
// rest-pose height (file units).
nlohmann::json MotionInfoJson(const Motion& motion);
// The same as readable text, a few lines.
std::string MotionInfoText(const Motion& motion);

}  // namespace vbc
