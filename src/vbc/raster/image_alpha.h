// A BGR image with an alpha channel added: the RGBA frames vbc writes (synthesis, ground truth,
// held-out truth) are the colour image with the actor's coverage or mask as alpha.
#pragma once

#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace vbc {

// `bgr` (CV_8UC3) with `alpha` (CV_8UC1, the same size) as its fourth channel: CV_8UC4, BGRA.
inline cv::Mat BgraWithAlpha(const cv::Mat& bgr, const cv::Mat& alpha) {
  cv::Mat bgra;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  std::vector<cv::Mat> channels;
  cv::split(bgra, channels);
  channels[3] = alpha;
  cv::merge(channels, bgra);
  return bgra;
}

}  // namespace vbc
