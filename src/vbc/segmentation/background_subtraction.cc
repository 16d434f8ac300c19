#include "vbc/segmentation/background_subtraction.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

void SubtractionOptions::Check() const {
  auto bad = [](const char* field, double value, const char* rule) {
    throw InputError("", fmt::format("SubtractionOptions::{}", field), fmt::format("{} must be {}", value, rule));
  };
  if (!(noise_sigma >= 0)) bad("noise_sigma", noise_sigma, ">= 0");
  if (!(min_noise_sigma > 0)) bad("min_noise_sigma", min_noise_sigma, "> 0");
  if (!(threshold_sigmas > 0)) bad("threshold_sigmas", threshold_sigmas, "> 0");
  if (!(shadow_min_brightness > 0 && shadow_min_brightness < shadow_max_brightness))
    bad("shadow_min_brightness", shadow_min_brightness, "in (0, shadow_max_brightness)");
  if (!(shadow_max_brightness < 1)) bad("shadow_max_brightness", shadow_max_brightness, "< 1");
  if (!(shadow_max_chroma >= 0 && shadow_max_chroma < 1)) bad("shadow_max_chroma", shadow_max_chroma, "in [0, 1)");
  if (!(shadow_noise_sigmas >= 0)) bad("shadow_noise_sigmas", shadow_noise_sigmas, ">= 0");
}

namespace {

void CheckPair(const cv::Mat& image, const cv::Mat& plate) {
  if (image.type() != CV_8UC3 || plate.type() != CV_8UC3)
    throw InputError("", "background subtraction", "image and plate must be 8-bit colour images");
  if (image.size() != plate.size())
    throw InputError("", "background subtraction",
                     fmt::format("the image is {}x{}, its plate {}x{}", image.cols, image.rows, plate.cols, plate.rows));
}

}  // namespace

double EstimateDifferenceSigma(const cv::Mat& image, const cv::Mat& plate) {
  CheckPair(image, plate);
  // Histogram of |difference| over all channels: its median, without sorting millions of values.
  std::array<int64_t, 256> histogram{};
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* a = image.ptr<uint8_t>(y);
    const uint8_t* b = plate.ptr<uint8_t>(y);
    for (int x = 0; x < image.cols * 3; ++x) ++histogram[std::abs(int{a[x]} - int{b[x]})];
  }
  // The median of |difference|, then again over the differences within 3 sigma of the first
  // estimate: the actor and its shadow (often a tenth of the image) no longer lift it. A normal
  // truncated at 3 sigma has nearly the same median (0.6720 sigma instead of 0.6745).
  auto median_below = [&](int limit) {
    int64_t total = 0;
    for (int d = 0; d <= limit; ++d) total += histogram[d];
    int64_t below = 0;
    for (int d = 0; d <= limit; ++d) {
      if (2 * (below + histogram[d]) >= total) {
        // Interpolate inside the bin: differences are integers, the noise is not.
        const double inside = histogram[d] > 0 ? (0.5 * total - below) / histogram[d] : 0.5;
        return std::max(0.0, d - 0.5 + inside);
      }
      below += histogram[d];
    }
    return static_cast<double>(limit);
  };
  const double first = median_below(255) / 0.6745;
  const int limit = std::clamp(static_cast<int>(std::ceil(3 * first)), 1, 255);
  return median_below(limit) / 0.6720;
}

SubtractionResult SubtractBackground(const SubtractionOptions& options, const cv::Mat& image,
                                     const cv::Mat& plate) {
  options.Check();
  CheckPair(image, plate);
  SubtractionResult result;
  result.noise_sigma = options.noise_sigma > 0 ? options.noise_sigma
                                               : std::max(options.min_noise_sigma, EstimateDifferenceSigma(image, plate));
  result.foreground = cv::Mat::zeros(image.size(), CV_8UC1);
  result.shadow = cv::Mat::zeros(image.size(), CV_8UC1);
  result.distance.create(image.size(), CV_32FC1);
  const double sigma = result.noise_sigma;
  const double threshold = options.threshold_sigmas * sigma;

  ParallelFor(image.rows, [&](int64_t row) {
    const int y = static_cast<int>(row);
    const uint8_t* in = image.ptr<uint8_t>(y);
    const uint8_t* bg = plate.ptr<uint8_t>(y);
    uint8_t* fg = result.foreground.ptr<uint8_t>(y);
    uint8_t* sh = result.shadow.ptr<uint8_t>(y);
    float* dist = result.distance.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x) {
      const double i0 = in[3 * x], i1 = in[3 * x + 1], i2 = in[3 * x + 2];
      const double b0 = bg[3 * x], b1 = bg[3 * x + 1], b2 = bg[3 * x + 2];
      const double d = std::sqrt((i0 - b0) * (i0 - b0) + (i1 - b1) * (i1 - b1) + (i2 - b2) * (i2 - b2));
      dist[x] = static_cast<float>(d / sigma);
      if (d <= threshold) continue;
      if (options.suppress_shadows) {
        // Brightness and chromaticity distortion against the plate.
        const double bb = b0 * b0 + b1 * b1 + b2 * b2;
        const double a = bb > 0 ? (i0 * b0 + i1 * b1 + i2 * b2) / bb : 0;
        const double c0 = i0 - a * b0, c1 = i1 - a * b1, c2 = i2 - a * b2;
        const double chroma = std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
        const double allowed = options.shadow_noise_sigmas * sigma + options.shadow_max_chroma * a * std::sqrt(bb);
        if (chroma <= allowed) {
          if (a >= options.shadow_min_brightness && a <= options.shadow_max_brightness) {
            sh[x] = 255;
            continue;
          }
          if (options.suppress_highlights && a > 1 && a * options.shadow_min_brightness <= 1) continue;
        }
      }
      fg[x] = 255;
    }
  });
  return result;
}

}  // namespace vbc
