// What the silhouette terms read of one camera's foreground mask (paper §4; Gall et al. 2009):
// distance fields to the actor and to its outline, and samples of the outline.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "vbc/geometry/types.h"

namespace vbc {

struct MaskField {
  int width = 0, height = 0;
  int area = 0;                  // actor pixels
  Vec2d centroid = Vec2d::Zero();  // mean actor pixel
  cv::Mat outside;               // CV_32F: distance (px) to the nearest actor pixel, 0 on it
  cv::Mat signed_distance;       // CV_32F: distance to the outline, > 0 outside, < 0 inside
  std::vector<Vec2d> contour;    // outline samples (actor pixels next to background), pixels
  bool empty() const { return area == 0; }
};

// `mask`: CV_8UC1, actor where >= 128. Outline samples every `contour_stride` pixels along it
// (>= 1).
MaskField MakeMaskField(const cv::Mat& mask, int contour_stride);

// Bilinear value of a CV_32F field at `pixel` and its gradient. Outside the image, the value at
// the nearest border point plus the distance beyond it (so points off screen are pulled back).
double SampleField(const cv::Mat& field, const Vec2d& pixel, Vec2d* gradient);

}  // namespace vbc
