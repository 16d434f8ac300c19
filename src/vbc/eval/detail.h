// Detail: how much fine structure an image keeps where the truth shows the actor (issue 25). PSNR
// rewards blur; this does not: a blurred result keeps less detail than the truth (ratio < 1), a
// sharpened or noisy one more (ratio > 1).
//
// Detail of an image over a region = the mean over the region's pixels of |∇²(G_σ * grey)|, grey =
// BT.601 luma (0.299 R + 0.587 G + 0.114 B, not rounded, 8-bit units), G_σ a Gaussian of σ =
// `blur_sigma_px` truncated at ceil(3σ) pixels, ∇² the 4-neighbour Laplacian; borders reflect
// (BORDER_REFLECT_101). The region is the truth's actor mask eroded by a disk of radius
// `erosion_px` (the silhouette's own edge would count otherwise; pixels beyond the image count as
// actor). The detail ratio is the result's detail over the truth's, on the same region.
#pragma once

#include <opencv2/core.hpp>

namespace vbc {

struct DetailOptions {
  // σ of the Gaussian blur before the Laplacian, pixels (issue 25: 1; suppresses pixel noise and
  // JPEG blocks); > 0.
  double blur_sigma_px = 1.0;
  // Radius of the disk the truth's actor mask is eroded by, pixels (issue 25: 2); >= 0.
  int erosion_px = 2;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// The truth's mask (CV_8UC1, > 0 = actor) eroded by options.erosion_px: 0 / 255.
cv::Mat DetailRegion(const DetailOptions& options, const cv::Mat& truth_mask);

// Mean |Laplacian| of the blurred grey image (CV_8UC3 BGR) over the region (CV_8UC1, > 0 =
// inside); computed on the region's bounding box grown by the filters' reach, so equal to filtering
// the whole image. NaN when the region is empty.
double MeanDetail(const DetailOptions& options, const cv::Mat& bgr, const cv::Mat& region);

// MeanDetail(result) / MeanDetail(truth) over the region; NaN when the region is empty or the
// truth has no detail there.
double DetailRatio(const DetailOptions& options, const cv::Mat& result, const cv::Mat& truth,
                   const cv::Mat& region);

}  // namespace vbc
