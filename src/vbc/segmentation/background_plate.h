// Background plates for segmentation: a camera's view of the empty set. A studio shoots them
// (`vbc studio capture` stores one per camera, a user gives them with --background); without one,
// the temporal median of frames spread over the capture stands in: wherever the actor moves on,
// the median is the background (Piccardi 2004, "Background subtraction techniques: a review").
#pragma once

#include <vector>

#include <opencv2/core.hpp>

namespace vbc {

// Per-pixel, per-channel median of `frames` (all CV_8UC3 of one size, at least one). For an even
// count the lower of the two middle values. Throws InputError when the frames disagree in size or
// type.
cv::Mat MedianPlate(const std::vector<cv::Mat>& frames);

// Up to `count` frame indices spread evenly over [0, num_frames), ascending, distinct.
std::vector<int> SpreadFrames(int num_frames, int count);

}  // namespace vbc
