// LDR ꟻLIP: the difference a viewer sees when flipping between a test image and its reference
// (Andersson, Nilsson, Akenine-Möller, Oskarsson, Åström, Fairchild 2020, "ꟻLIP: A Difference
// Evaluator for Alternating Images", Proc. ACM Comput. Graph. Interact. Tech. 3(2)). Written from
// the paper's description; per pixel in [0, 1], 0 = no visible difference, lower is better.
//
// The two pipelines of the paper, per image (sRGB in [0, 1], from 8-bit BGR):
//  colour   sRGB -> linear RGB -> XYZ (D65; the white is linear RGB (1, 1, 1)) -> YCxCz opponent
//           space (Y = 116 Y/Yn - 16, Cx = 500 (X/Xn - Y/Yn), Cz = 200 (Y/Yn - Z/Zn)); each channel
//           convolved with its contrast-sensitivity filter; back to linear RGB, clamped to [0, 1];
//           CIELAB with the Hunt adjustment (a*, b* scaled by L*/100). Colour difference: HyAB
//           |ΔL| + ‖(Δa, Δb)‖, raised to qc and mapped onto [0, 1] piecewise linearly: [0, pc·cmax]
//           -> [0, pt], [pc·cmax, cmax] -> [pt, 1], cmax = (HyAB of pure green and pure blue)^qc.
//  feature  the achromatic channel (Y/Yn, i.e. (Y + 16) / 116) convolved with the x and y first
//           (edges) and second (points) derivatives of a Gaussian of σ = w/2 degrees; each kernel's
//           positive weights sum to 1 and its negative weights to -1. Per image the edge and point
//           magnitudes ‖(Gx, Gy)‖; feature difference ((1/√2) max(|Δedge|, |Δpoint|))^qf.
//  error    colour_difference^(1 - feature_difference).
// Contrast sensitivity: in the frequency domain (cycles per degree f) each channel's CSF is
// a1 exp(-b1 f²) + a2 exp(-b2 f²) (achromatic: a1 = 1, b1 = 0.0047, a2 = 0; red-green: 1, 0.0053,
// 0; blue-yellow: 34.1, 0.04, 13.5, 0.025); its spatial filter, x in degrees from the centre, is
// a1 √(π/b1) exp(-π² x²/b1) + a2 √(π/b2) exp(-π² x²/b2), sampled at 1/ppd degrees per pixel over a
// square of radius ceil(3 √(b_max / (2π²)) ppd) pixels (b_max = 0.04, the widest Gaussian) and
// normalized to sum 1. The feature kernels reach ceil(3σ) pixels. Borders repeat the edge pixel.
//
// Implementation: every kernel is a (sum of) separable Gaussian(s), filtered as rows then columns
// (cv::sepFilter2D, float); ComputeFlipMapReference is the plain 2D convolution in double that
// the tests compare it with.
#pragma once

#include <opencv2/core.hpp>

namespace vbc {

struct FlipOptions {
  // Pixels per degree of visual angle of the viewer, > 0. The paper's default 67 is a 0.7 m wide
  // 3840-pixel monitor seen from 0.7 m; the filters widen with it.
  double pixels_per_degree = 67.0;
  // Exponent compressing the HyAB colour difference (paper: qc = 0.7); in (0, 1].
  double qc = 0.7;
  // Fraction of cmax below which colour differences are spread over [0, pt] (paper: pc = 0.4);
  // in (0, 1).
  double pc = 0.4;
  // Error at pc·cmax (paper: pt = 0.95); in (0, 1).
  double pt = 0.95;
  // Exponent of the feature difference (paper: qf = 0.5); in (0, 1].
  double qf = 0.5;
  // Width w of the feature detectors' Gaussian, degrees; σ = w/2 (paper: 0.082); > 0.
  double feature_width_deg = 0.082;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// The ꟻLIP error map (CV_32FC1, values in [0, 1]) of `test` against `reference` (both CV_8UC3 BGR
// sRGB, the same size).
cv::Mat ComputeFlipMap(const FlipOptions& options, const cv::Mat& test, const cv::Mat& reference);

// The mean of the error map over the region (CV_8UC1, > 0 = inside; must not be empty), computed
// only on the region's bounding box grown by the filters' reach, so equal to averaging
// ComputeFlipMap's map over the region.
double ComputeFlip(const FlipOptions& options, const cv::Mat& test, const cv::Mat& reference,
                   const cv::Mat& region);

// Direct 2D convolutions in double precision per pixel: the reference for ComputeFlipMap (slow;
// for tests on small images).
cv::Mat ComputeFlipMapReference(const FlipOptions& options, const cv::Mat& test,
                                const cv::Mat& reference);

}  // namespace vbc
