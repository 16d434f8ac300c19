// Segmentation guided by a shape prior: the tracked mesh projected into the camera, or before
// any tracking the region of the actor's 2D keypoints. Far from the
// projection nothing is the actor (a passer-by, a moving chair, a shadow the subtraction kept);
// deep inside it everything is, even where the actor's colour happens to be the background's.
// In the band around the projection's edge GrabCut (Rother, Kolmogorov and Blake 2004, OpenCV's
// cv::grabCut) decides from colour models of actor and background what the subtraction could
// not: a pixel that moved is probably the actor, a cast shadow probably not (dark shoes look like
// one), and a pixel that is the plate's colour is background whatever the colour models say
// (GrabCut's smoothness would otherwise close the gap between two legs). Band widths are
// fractions of the prior's height, so the same options serve a 250-pixel studio actor and a 900-pixel one in a 1080p video.
#pragma once

#include <opencv2/core.hpp>

#include "vbc/segmentation/background_subtraction.h"

namespace vbc {

struct PriorRefinementOptions {
  // Pixels farther than this outside the projection are background, as a fraction of the
  // projection's bounding-box height, (0, 1).
  double outer_band = 0.05;
  // Pixels deeper than this inside the projection are the actor, as a fraction of the
  // projection's height (the tracking's error should stay below it), [0, 1).
  double inner_band = 0.015;
  // Pixels this many noise sigmas from the plate inside the outer band are certainly the actor
  // (not left to the colour models), > 0.
  double certain_sigmas = 12.0;
  // ... and at least this far from it in 8-bit RGB levels, >= 0: compressed footage looks almost
  // noiseless (JPEG's sigma ~1 level), and a limb's soft shadow on a mat is then many "sigmas"
  // away; the studio's noise (sigma ~2.3) already puts 12 sigmas above it.
  double certain_min_levels = 25.0;
  // GrabCut iterations, >= 1.
  int iterations = 3;
  // GrabCut runs on a copy of the region around the prior shrunk to at most this many pixels (a
  // studio's 640x480 region is smaller; a 1080p video's is not), and decides the probable pixels
  // at full resolution from its answer scaled back up; >= 1000.
  int max_grabcut_pixels = 250000;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// Where the actor is before colours are looked at (all CV_8UC1 0/255 of the image's size).
struct ShapePrior {
  cv::Mat sure;           // certainly the actor
  cv::Mat possible;       // may be the actor; everything outside is background
  cv::Mat unknown_plate;  // empty, or 255 where the plate does not show the background but a
                          // guess of it (a median plate behind an actor who never left, filled in
                          // from around): there the subtraction's answer is only probable, and
                          // the colour models decide
  cv::Mat likely;         // empty, or 255 where the prior's shape itself is (a projected mesh):
                          // in `unknown_plate` pixels it, not the subtraction, starts the colour
                          // models (inside it probable actor, outside probable background)
};

// The bands of a projected mesh (`projection` CV_8UC1 0/255): sure = deeper than inner_band
// inside it, possible = up to outer_band outside it, likely = the projection.
ShapePrior MeshShapePrior(const PriorRefinementOptions& options, const cv::Mat& projection);

// `image` CV_8UC3; `subtraction` its background subtraction; `foreground` CV_8UC1 0/255 (the
// subtraction's foreground, cleaned); the prior's masks, all one size. Returns the refined 0/255
// mask; an empty `possible` gives an empty mask.
cv::Mat RefineWithPrior(const PriorRefinementOptions& options, const cv::Mat& image,
                        const SubtractionResult& subtraction, const cv::Mat& foreground,
                        const ShapePrior& prior);

}  // namespace vbc
