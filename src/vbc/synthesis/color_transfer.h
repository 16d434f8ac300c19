// Linear colour transfer between two warps of the same target (Xu et al. 2011, §6; DESIGN.md §5.2):
// when a further camera fills pixels the first warp left empty, its colours are adjusted "to what is
// already there with a linear colour transform fitted on the overlap".
//
// Model: c' = A c + b per pixel, c a colour vector in the image's own channel order (BGR for
// OpenCV images), A 3x3, b in colour levels (0..255). Fitted by weighted least squares on the
// overlap pixels,
//   minimize  sum_i w_i |(A s_i + b - t_i) / 255|^2  +  ridge_lambda * (sum_i w_i) * |A - I|_F^2,
// s_i the source colour, t_i the target colour. The ridge term pulls A toward the identity where the
// overlap's colours span too little of colour space to determine it (b is not regularized). Robust
// fitting reweights with Huber or Tukey weights (IRLS) at a threshold of `robust_threshold_sigmas`
// times the residuals' robust spread (1.4826 * median), so misaligned pixels of the overlap lose
// their say.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <string_view>

#include "vbc/geometry/types.h"
#include "vbc/util/json_io.h"

namespace vbc {

// c' = A c + b, colours in levels 0..255.
struct ColorTransform {
  Mat3d A = Mat3d::Identity();
  Vec3d b = Vec3d::Zero();

  // Unclamped.
  Vec3d Apply(const Vec3d& color) const { return A * color + b; }
  // Rounded and clamped to [0, 255].
  cv::Vec3b Apply(const cv::Vec3b& color) const;
  // Transforms the pixels of `bgr` (CV_8UC3) where `mask` (CV_8U, same size) is nonzero, or every
  // pixel when `mask` is empty; rounded and clamped to [0, 255]. InputError on type/size mismatch.
  void ApplyInPlace(const cv::Mat& mask, cv::Mat* bgr) const;
  // |A - I|_max <= tolerance and |b|_max <= tolerance * 255.
  bool IsIdentity(double tolerance = 1e-12) const;
  Json ToJson() const;  // {"A": [[row0], [row1], [row2]], "b": [b0, b1, b2]}
};

// Inverse of ColorTransform::ToJson; InputError names `source` and the field.
ColorTransform ColorTransformFromJson(const Json& json, const std::string& source);

enum class ColorFitLoss {
  kLeastSquares,  // one plain least-squares fit
  kHuber,         // IRLS, weight min(1, k / r)
  kTukey,         // IRLS, weight (1 - (r / k)^2)^2 for r < k, else 0 (ignores gross outliers)
};
// "least_squares", "huber", "tukey".
std::string ToString(ColorFitLoss loss);
// Inverse of ToString (case-insensitive); InputError lists the accepted names.
ColorFitLoss ColorFitLossFromString(std::string_view name,
                                    const std::string& source = "colour fit loss");

struct ColorFitOptions {
  int min_pixels = 100;                     // fewer overlap pixels: identity, not fitted; >= 4
  double ridge_lambda = 1e-4;               // weight of |A - I|_F^2 (colours in [0, 1]), >= 0
  ColorFitLoss loss = ColorFitLoss::kHuber;  // robust reweighting of misaligned pixels
  int robust_iterations = 4;                // reweighted fits after the first (not for least
                                            // squares), >= 0
  double robust_threshold_sigmas = 2.0;     // k = this * 1.4826 * median residual, > 0
  double min_robust_threshold = 1.0;        // floor of k, colour levels, > 0

  // Throws InputError naming the option, the value and the rule.
  void Check() const;
  Json ToJson() const;
};

// What a fit found; synthesis reports it per hole.
struct ColorFitSummary {
  ColorTransform transform;   // identity when !fitted
  bool fitted = false;        // false: too few pixels or degenerate colours (see `note`)
  std::string note;           // why it was not fitted, or what was simplified
  int num_pixels = 0;         // overlap pixels
  int iterations = 0;         // least-squares solves
  double rms_before = 0;      // RMS |s - t| over the overlap, colour levels
  double rms_after = 0;       // RMS |A s + b - t| (unclamped) over the overlap, colour levels
  double inlier_fraction = 1;  // share of overlap pixels with final robust weight >= 0.5

  Json ToJson() const;
};

// Fits the transform mapping `source_bgr` onto `target_bgr` (both CV_8UC3, same size) on the
// pixels where `overlap_mask` (CV_8U, same size) is nonzero. InputError on bad options or a
// type/size mismatch. When the overlap's colours are rank-deficient (e.g. one flat colour), only
// the offset b is fitted (A = I) and `note` says so.
ColorFitSummary FitColorTransform(const ColorFitOptions& options, const cv::Mat& source_bgr,
                                  const cv::Mat& target_bgr, const cv::Mat& overlap_mask);

}  // namespace vbc
