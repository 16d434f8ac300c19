// Pictures to check a tracking by eye: the tracked mesh drawn over a database's images (its
// outline and a translucent fill, plus the skeleton's canonical joints), every camera of a frame
// side by side. `vbc db overlay`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"

namespace vbc {

struct OverlayOptions {
  std::string sequence;        // sequence name; empty = the first
  std::string frames;          // frames to draw, a:b:step; empty = 4 spread over the sequence
  int tile_height = 360;       // height of one camera's tile, pixels (>= 32)
  bool true_pose = false;      // draw the true pose (virtual studio) instead of the tracked one
  bool full_frame = false;     // whole images; default: each tile zoomed onto the drawn mesh
  void Check() const;
};

// The tracked mesh over one image (BGR): fill, outline, canonical joints.
// `box` (may be null) receives the mesh's bounding box in the image.
cv::Mat DrawPoseOverlay(const Actor& actor, const Camera& camera, const cv::Mat& image, const Pose& pose,
                        cv::Rect* box = nullptr);

// One PNG per frame (`<sequence>_frame_NNNNNN.png`, all cameras in a row) into `output`; returns
// the files written.
std::vector<std::filesystem::path> WriteTrackingOverlays(const OverlayOptions& options,
                                                         const std::filesystem::path& database,
                                                         const std::filesystem::path& output);

}  // namespace vbc
