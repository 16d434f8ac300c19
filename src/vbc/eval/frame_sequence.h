// A folder of frames to evaluate: a synthesized result or the studio's ground truth.
//
// Layout: the frames are the folder's *.png files (any names; `frame_000000.png`, ... as vbc writes
// them; hidden files, whose name starts with '.', are not frames), in sorted file-name order. The
// foreground mask of a frame comes from, in this order:
//  1. an optional `masks/` subfolder with one *.png per frame (sorted the same way; a pixel is
//     foreground when its grey value is > 127);
//  2. the frame's alpha channel when it is RGBA (foreground when alpha > 127);
//  3. otherwise (RGB frames, no masks/) the whole image counts as foreground, so the actor region
//     of such a frame is the whole image.
// An optional `head_masks/` subfolder (as `vbc studio render` writes for the truth; sorted and
// thresholded as masks/) holds the pixels of the actor's head facets, for the head metrics.
// The colour of RGBA frames is used as stored (not composited). Grey frames are expanded to three
// channels, 16-bit frames are scaled to 8 bits.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

namespace vbc {

// One decoded frame: colour CV_8UC3 (BGR) and foreground mask CV_8UC1 (0 / 255).
struct EvalFrame {
  cv::Mat bgr;
  cv::Mat mask;
  cv::Mat head_mask;  // CV_8UC1 (0 / 255) from head_masks/; empty when the folder has none.
};

struct FrameSequence {
  std::filesystem::path folder;
  std::vector<std::filesystem::path> frame_files;  // Sorted.
  std::vector<std::filesystem::path> mask_files;   // Sorted; empty when there is no masks/.
  std::vector<std::filesystem::path> head_mask_files;  // Sorted; empty without head_masks/.
  cv::Size size;                                   // Of the first frame; every frame must match.

  int num_frames() const { return static_cast<int>(frame_files.size()); }
};

// Lists the frames (and masks) of a folder and decodes the first frame for its size. InputError
// for a missing folder, a folder without *.png frames, a masks/ or head_masks/ folder whose count
// differs from the frames', an undecodable first frame, an unfinished result or one whose
// summary.json lists another frame count (output_folder.h: CheckCompleteResult).
FrameSequence OpenFrameSequence(const std::filesystem::path& folder);

// Decodes frame `index`. InputError naming the file when it cannot be decoded or its size (or its
// mask's) differs from the sequence's.
EvalFrame LoadFrame(const FrameSequence& sequence, int index);

// InputError naming both folders when the frame counts or the frame sizes differ.
void CheckSequencesMatch(const FrameSequence& result, const FrameSequence& truth);

}  // namespace vbc
