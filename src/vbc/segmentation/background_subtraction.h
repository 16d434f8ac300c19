// Background subtraction against a clean plate, with shadow suppression.
//
// A pixel is background when its colour is the plate's within the sensor noise. Otherwise it is a
// cast shadow when it is the plate's colour darkened, the brightness/chromaticity model of
// Horprasert, Harwood and Davis 1999 ("A statistical approach for real-time robust background
// subtraction and shadow detection"): with I the pixel and B the plate (RGB), the brightness
// distortion a = (I . B) / (B . B) scales the plate onto the pixel and the chromaticity distortion
// |I - a B| is what scaling cannot explain. A shadow has a in [shadow_min_brightness,
// shadow_max_brightness] and a chromaticity distortion within the noise plus shadow_max_chroma of
// the darkened plate's brightness (shadows are lit by the ambient light alone, a little bluer).
// Optionally a "highlight", the reverse (a shadow in the plate), is background too. Everything
// else is foreground.
//
// Colours are the 8-bit BGR values; the noise is in 8-bit levels per channel.
#pragma once

#include <opencv2/core.hpp>

namespace vbc {

struct SubtractionOptions {
  // Standard deviation of the difference of an image and its plate per channel, 8-bit levels;
  // 0 = estimated from the image (EstimateDifferenceSigma), >= 0.
  double noise_sigma = 0;
  // Lower bound of an estimated noise, levels, > 0 (compressed footage can look noiseless).
  double min_noise_sigma = 1.0;
  // A pixel differs from the plate when the RGB distance exceeds this many noise sigmas, > 0.
  double threshold_sigmas = 4.0;
  // Brightness of a cast shadow relative to the plate, 0 < min < max < 1.
  double shadow_min_brightness = 0.35;
  double shadow_max_brightness = 0.97;
  // Chromaticity distortion a shadow may have: shadow_noise_sigmas noise sigmas plus this
  // fraction of the darkened plate's brightness, [0, 1) and >= 0.
  double shadow_max_chroma = 0.03;
  double shadow_noise_sigmas = 2.0;
  // Recognize cast shadows at all (off: every change is foreground).
  bool suppress_shadows = true;
  // Also take a pixel brighter than the plate by up to 1 / shadow_min_brightness, with the
  // plate's chromaticity, for background: a shadow that is in the plate but not in the image. For
  // temporal-median plates, which keep the actor's shadow where he stood longest; off for clean
  // plates (a white shirt before a grey wall would vanish).
  bool suppress_highlights = false;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

struct SubtractionResult {
  cv::Mat foreground;   // CV_8UC1, 255 where the pixel is foreground, else 0
  cv::Mat shadow;       // CV_8UC1, 255 where the pixel is a cast shadow on the background
  cv::Mat distance;     // CV_32FC1, RGB distance to the plate in noise sigmas
  double noise_sigma = 0;  // the sigma used (given or estimated)
};

// Robust per-channel sigma of image - plate over the whole image, from the median absolute
// difference: the background covers most pixels, and a second pass over the differences within
// 3 sigma of the first estimate keeps the actor from lifting it.
double EstimateDifferenceSigma(const cv::Mat& image, const cv::Mat& plate);

// `image` and `plate` CV_8UC3 of one size (else InputError).
SubtractionResult SubtractBackground(const SubtractionOptions& options, const cv::Mat& image,
                                     const cv::Mat& plate);

}  // namespace vbc
