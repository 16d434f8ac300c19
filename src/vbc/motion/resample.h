// Time resampling and frame selection of motions.
#pragma once

#include <string>

#include "vbc/motion/motion.h"

namespace vbc {

// Resamples to `target_fps` (> 0): frame i of the result is at time i / target_fps, up to the
// last source frame's time; rotations are slerped and the root translation lerped between the
// two nearest source frames. Frames at times that coincide with source frames reproduce them.
// A clip of n frames at fps f gives floor((n - 1) * target / f) + 1 frames.
Motion ResampleMotion(const Motion& motion, double target_fps);

// Frames begin, begin + step, ... below end (Python slice semantics without negatives).
struct FrameRange {
  int begin = 0;   // first frame, >= 0
  int end = -1;    // one past the last frame; -1 = the clip's end
  int step = 1;    // >= 1
};

// Parses "a:b:step", "a:b", "a:", ":b", "::step" or "a" (the single frame a). Empty fields take
// the defaults. `source` names the flag or file in errors.
FrameRange ParseFrameRange(const std::string& spec, const std::string& source = "--frames");

// The frame indices a range selects in a clip of `num_frames` frames. Throws InputError (naming
// `source`) when the range is empty or reaches past the clip.
std::vector<int> FrameIndices(const FrameRange& range, int num_frames, const std::string& source);

// The selected frames; fps becomes fps / step. Throws InputError when the range is empty or
// reaches past the clip.
Motion SelectFrames(const Motion& motion, const FrameRange& range);

}  // namespace vbc
