// One camera's foreground mask of one frame, as a short list of steps (DESIGN.md §10 item 2):
//   1. background subtraction against the plate, cast shadows suppressed (background_subtraction.h);
//   2. clean-up: specks removed, pinholes filled (mask_cleanup.h);
//   3. with a shape prior (the tracked mesh projected): GrabCut between the prior's bands
//      (prior_refinement.h), which also drops whatever moves far from the actor, and the clean-up
//      again.
#pragma once

#include <opencv2/core.hpp>

#include "vbc/segmentation/background_subtraction.h"
#include "vbc/segmentation/mask_cleanup.h"
#include "vbc/segmentation/prior_refinement.h"

namespace vbc {

struct SegmentationOptions {
  SubtractionOptions subtraction;
  CleanupOptions cleanup;
  PriorRefinementOptions prior;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

struct ViewSegmentation {
  cv::Mat mask;             // CV_8UC1, 0 background, 255 actor
  double noise_sigma = 0;   // of the image against its plate, 8-bit levels
  int shadow_pixels = 0;    // pixels recognized as cast shadow
  cv::Mat shadow;           // CV_8UC1, 255 where a cast shadow lies outside the mask
  bool used_prior = false;  // step 3 ran
};

// `image`, `plate` CV_8UC3 of one size; `prior` CV_8UC1 0/255 of that size (the projected
// mesh), or empty for none.
ViewSegmentation SegmentView(const SegmentationOptions& options, const cv::Mat& image,
                             const cv::Mat& plate, const cv::Mat& prior);
// The same with a prior given as its bands (e.g. from 2D keypoints); null = none.
ViewSegmentation SegmentView(const SegmentationOptions& options, const cv::Mat& image,
                             const cv::Mat& plate, const ShapePrior* prior);

}  // namespace vbc
