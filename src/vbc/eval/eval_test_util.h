// Generated test images for the eval tests: seeded textures with structure, actor masks, frame
// folders written as vbc writes them.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <random>
#include <vector>

#include "vbc/eval/frame_sequence.h"

namespace vbc::testing {

// Random rectangles of random colours (edges), stripes of a few orientations and blurred noise
// (fine texture), values in [lo, hi].
inline cv::Mat TexturedImage(uint32_t seed, cv::Size size, int lo = 30, int hi = 225) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  cv::Mat image(size, CV_64FC3, cv::Scalar(128, 128, 128));
  for (int i = 0; i < 24; ++i) {
    const int x = static_cast<int>(u(rng) * size.width), y = static_cast<int>(u(rng) * size.height);
    const int w = 3 + static_cast<int>(u(rng) * size.width / 3);
    const int h = 3 + static_cast<int>(u(rng) * size.height / 3);
    cv::rectangle(image, cv::Rect(x - w / 2, y - h / 2, w, h),
                  cv::Scalar(255 * u(rng), 255 * u(rng), 255 * u(rng)), cv::FILLED);
  }
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) {
      cv::Vec3d& p = image.at<cv::Vec3d>(r, c);
      p[0] += 30 * std::sin(0.9 * c + 0.3 * r);
      p[1] += 30 * std::sin(0.5 * r - 0.7 * c);
      p[2] += 30 * std::sin(1.3 * c);
    }
  }
  cv::Mat noise(size, CV_64FC3);
  cv::theRNG().state = seed;
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(40));
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 0.8);
  image += noise;
  // Map into [lo, hi].
  cv::Mat out;
  image = cv::max(cv::min(image, 255.0), 0.0);
  image.convertTo(out, CV_8UC3, (hi - lo) / 255.0, lo);
  return out;
}

// An ellipse "actor" in the middle of the image.
inline cv::Mat ActorMask(cv::Size size) {
  cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(size.width / 2, size.height / 2),
              cv::Size(size.width / 4, size.height / 3), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  return mask;
}

// Shifts content `dx` pixels to the right; the uncovered column repeats the border.
inline cv::Mat ShiftRight(const cv::Mat& image, int dx, int border = cv::BORDER_REPLICATE) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, 0);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_NEAREST, border, cv::Scalar::all(0));
  return out;
}

inline EvalFrame ShiftFrame(const EvalFrame& frame, int dx) {
  return {ShiftRight(frame.bgr, dx), ShiftRight(frame.mask, dx, cv::BORDER_CONSTANT)};
}

// Writes frames as RGBA frame_%06d.png (mask in alpha) into a fresh folder.
inline void WriteRgbaFrames(const std::filesystem::path& folder, const std::vector<EvalFrame>& frames) {
  std::filesystem::remove_all(folder);
  std::filesystem::create_directories(folder);
  for (size_t i = 0; i < frames.size(); ++i) {
    std::vector<cv::Mat> channels;
    cv::split(frames[i].bgr, channels);
    channels.push_back(frames[i].mask);
    cv::Mat rgba;
    cv::merge(channels, rgba);
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06zu.png", i);
    cv::imwrite((folder / name).string(), rgba);
  }
}

}  // namespace vbc::testing
