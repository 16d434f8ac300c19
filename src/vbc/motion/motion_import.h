// Motion import through Assimp: BVH, FBX, glTF/GLB.
//
// The skeleton is the node hierarchy of the animated nodes: every node with an animation channel
// and every node between two of them, under the top-most animated node (when the file animates
// several separate hierarchies, the largest is kept and a note says what was dropped). Assimp's
// "$AssimpFbx$" helper nodes are folded into the joints they belong to; BVH end sites
// ("End Site", Assimp's "EndSite_<joint>") and Blender "_end" leaves are not joints, their
// offsets are kept as Motion::end_sites.
//
// Rest pose = the nodes' static transforms (BVH: offsets with identity rotations). Each frame
// samples every channel at the frame time (lerp positions, slerp rotations), composes world
// transforms (scale folded into offsets) and stores pose.rotation = rest_rotation^-1 * (the
// joint's rotation relative to its parent joint). Non-root joint translations are not animated
// in vbc's skeleton model: animated translations of inner joints are dropped (with a note).
//
// BVH: Assimp's BVH loader drops the ROOT OFFSET from the root's position channels; by default
// it is added back (root position = OFFSET + channels, the BVH definition; see
// MotionImportOptions::bvh_root_offset). Before Assimp parses BVH text, ValidateBvh checks it
// and reports malformed input with file and line. Frame rate: BVH "Frame Time"; FBX Assimp's
// ticks per second (keys in frames); glTF the smallest key interval.
// Up axis: BVH and glTF are +Y up; FBX uses the scene metadata (UpAxis, FrontAxis, CoordAxis)
// when present, else +Y. Lengths stay in file units.
#pragma once

#include <filesystem>
#include <string>

#include "vbc/motion/motion.h"

namespace vbc {

enum class UpAxisChoice { kAuto, kY, kZ };
const char* UpAxisChoiceName(UpAxisChoice choice);  // "auto", "y", "z"
// Throws InputError listing the accepted names.
UpAxisChoice UpAxisChoiceFromName(const std::string& name);

enum class BvhRootOffset {
  kAdd,     // root position = ROOT OFFSET + position channels (BVH definition)
  kIgnore,  // root position = position channels (what Assimp and Blender do)
};
const char* BvhRootOffsetName(BvhRootOffset mode);  // "add", "ignore"
BvhRootOffset BvhRootOffsetFromName(const std::string& name);

struct MotionImportOptions {
  // Which animation of the file (Assimp's order); >= 0.
  int animation_index = 0;
  // Up axis of the file: auto (BVH/glTF +Y, FBX from metadata), or forced.
  UpAxisChoice up_axis = UpAxisChoice::kAuto;
  // BVH root translation convention (see BvhRootOffset).
  BvhRootOffset bvh_root_offset = BvhRootOffset::kAdd;
  // Sampling rate in frames per second; 0 = the file's own rate; otherwise > 0.
  double sample_fps = 0.0;
  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// Imports a motion; throws InputError naming the file (and the line for BVH) on bad input.
Motion ImportMotion(const MotionImportOptions& options, const std::filesystem::path& path);

}  // namespace vbc
