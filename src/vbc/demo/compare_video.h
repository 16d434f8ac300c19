// Side-by-side comparison video (demo/compare.mp4): the ground truth and each result, one tile per
// sequence in the order given, each under a label, frame by frame.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace vbc {

struct CompareVideoOptions {
  // Scale of every tile relative to the frames' size, (0, 1]; 0.5 puts four 640x480 tiles in 1280
  // pixels.
  double tile_scale = 0.5;
  // Height of the label bar above the tiles, pixels; >= 12.
  int label_height = 28;
  double fps = 30;  // > 0.
  // Region of the frames shown in every tile (before scaling); empty = the whole frame. Must lie
  // inside the frames.
  cv::Rect crop;
  bool quiet = false;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// One labelled tile per frame folder (frame_sequence.h layout: RGBA or RGB PNGs; the stored colour
// is shown, i.e. the composited frame). Every folder must have the same frame count and size.
cv::Mat CompareFrame(const CompareVideoOptions& options, const std::vector<std::string>& labels,
                     const std::vector<cv::Mat>& frames_bgr);

// Writes the side-by-side H.264 mp4 atomically and returns its frame count. InputError when there
// is no sequence, a label is empty, or the folders differ in frame count or size (naming them).
int WriteCompareVideo(const CompareVideoOptions& options,
                      const std::vector<std::pair<std::string, std::filesystem::path>>& sequences,
                      const std::filesystem::path& output);

// One frame of the comparison as an image (PNG/JPEG by extension), written atomically: the image
// strips of docs/results.md. InputError as above, or when `frame` is outside the sequences.
void WriteCompareImage(const CompareVideoOptions& options,
                       const std::vector<std::pair<std::string, std::filesystem::path>>& sequences, int frame,
                       const std::filesystem::path& output);

}  // namespace vbc
