// A light BVH reader that validates the text before Assimp parses it (Assimp's own messages for
// malformed BVH are vague). Errors are InputErrors naming the file, the line and the problem:
// unbalanced braces, a CHANNELS count that disagrees with the listed names, unsupported channel
// names, missing "Frames:" / "Frame Time:", zero frames, a frame line with the wrong number of
// values, NaN/inf values, truncation (fewer frame lines than "Frames:" says, or a last line cut
// short), more frame lines than "Frames:" says (beyond one), and values beyond the limits of
// util/limits.h: joints nested deeper than kMaxBvhDepth or more than kMaxBvhJoints, more than
// kMaxMotionFrames frames, a frame time outside [1 / kMaxFrameRate, 1 / kMinFrameRate] s.
#pragma once

#include <string>
#include <vector>

#include "vbc/geometry/types.h"

namespace vbc {

struct BvhJointHeader {
  std::string name;
  int parent = -1;                    // index into BvhHeader::joints, -1 for the root
  Vec3d offset = Vec3d::Zero();       // OFFSET, file units
  std::vector<std::string> channels;  // e.g. Xposition Yposition Zposition Zrotation Xrotation ...
  bool has_end_site = false;
  Vec3d end_site = Vec3d::Zero();     // End Site OFFSET in this joint's frame
  int line = 0;                       // 1-based line of ROOT/JOINT
};

struct BvhHeader {
  std::vector<BvhJointHeader> joints;  // in file order (parents first)
  int num_frames = 0;
  double frame_time_s = 0.0;
  int num_channels = 0;  // sum of CHANNELS over joints (values per frame line)
  int extra_frame_lines = 0;  // frame lines after the declared frames (ignored), <= kMaxExtraBvhFrameLines
};

// Frame lines beyond "Frames:" that are tolerated (and ignored, as Assimp does).
inline constexpr int kMaxExtraBvhFrameLines = 1;

// Validates BVH text; `source` names the file in errors. Returns the parsed header.
BvhHeader ValidateBvh(const std::string& text, const std::string& source);

}  // namespace vbc
