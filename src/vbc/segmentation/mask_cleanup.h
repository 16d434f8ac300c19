// Clean-up of a per-pixel foreground decision: isolated noise pixels and specks go, pinholes in
// the actor close. No morphological opening or closing, which would round off fingers and the
// gaps between arms and body; sizes are fractions of the image so they hold at any resolution.
#pragma once

#include <opencv2/core.hpp>

namespace vbc {

struct CleanupOptions {
  // A connected foreground region is kept when its area is at least this fraction of the image,
  // [0, 1).
  double min_component_area = 2e-4;
  // ... and at least this fraction of the largest region's area (the actor), [0, 1].
  double min_component_of_largest = 0.02;
  // Background regions enclosed by foreground and smaller than this fraction of the image are
  // filled (noise inside the actor), [0, 1).
  double max_hole_area = 6e-5;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// `mask` CV_8UC1 (nonzero = foreground); returns a 0/255 mask.
cv::Mat CleanMask(const CleanupOptions& options, const cv::Mat& mask);

}  // namespace vbc
