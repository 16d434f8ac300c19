// Nearest pixel of a mask, for every pixel: what fills a hole or continues a surface beyond its
// silhouette takes from.
#pragma once

#include <opencv2/core.hpp>

namespace vbc {

// For every pixel of `source` (CV_8UC1), the (x, y) of the nearest non-zero pixel (Euclidean
// distance transform, 5x5 mask; a source pixel is its own nearest), as CV_32SC2; (-1, -1)
// everywhere when `source` has no non-zero pixel. `distance` (optional) receives the distances,
// CV_32FC1. `source` may be a region of a larger image: coordinates are within it.
cv::Mat NearestSourcePixel(const cv::Mat& source, cv::Mat* distance = nullptr);

// Gives every pixel of `missing` (CV_8UC1) in `image` (CV_8UC3) the colour of the nearest pixel of
// `valid` (CV_8UC1) with the same label in `labels` (CV_8UC1), or of any label where no valid pixel
// has its own. All the same size; `missing` and `valid` should not overlap.
void FillFromNearestOfSameLabel(const cv::Mat& valid, const cv::Mat& missing, const cv::Mat& labels, cv::Mat* image);

}  // namespace vbc
