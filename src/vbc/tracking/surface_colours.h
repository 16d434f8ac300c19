// The appearance model of the colour term (paper §4; Gall et al. 2009 keep the surface's colour
// consistent across cameras and over time): a reference colour per sampled vertex, learned from
// the cameras that see the vertex at a fitted pose and followed slowly over the sequence (the
// body turns under the lights). Silhouettes cannot tell a skin-coloured forearm in front of the
// shirt from one beside it; its colour can.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "vbc/tracking/frame_tracker.h"

namespace vbc {

struct SurfaceColours {
  // Per vertex of FrameTracker::sample_vertices(), in its order: the reference colour (linear
  // in the image's 8-bit values / 255, BGR) and whether it has been seen yet.
  std::vector<Vec3f> colour;
  std::vector<uint8_t> known;
  bool empty() const { return colour.empty(); }
  int NumKnown() const;
};

// The image a colour term samples: `bgr` (CV_8UC3) as CV_32FC3 in [0, 1], blurred with a
// Gaussian of `sigma_px` (a wider basin; detail finer than the tracking's accuracy is noise).
cv::Mat ColourImage(const cv::Mat& bgr, double sigma_px);

// The colour of each sample vertex at `pose` where cameras see it well inside their masks (the
// depth test against the posed mesh, and 2 px in from the outline): the per-channel median over
// those cameras. A vertex is known only when two cameras at least see it and the middle half of
// their colours lie within `max_spread` of each other, per channel (cameras agree on a surface
// point they all see; a limb fitted to the wrong place shows each camera something else).
SurfaceColours ObserveSurfaceColours(const FrameTracker& tracker,
                                     const FrameObservation& observation, const Pose& pose,
                                     double max_spread);

// Follows `observed` into `model` with `rate` in (0, 1]: unknown vertices take the observed
// colour; known ones move toward it by `rate` when the two agree within `max_change` (per
// channel), and are kept otherwise (a limb fitted to the wrong place must not repaint the model).
void UpdateSurfaceColours(const SurfaceColours& observed, double rate, double max_change,
                          SurfaceColours* model);

// How far `pose`'s surface lies from the appearance model `reference` in the images: the mean
// over every camera with a colour image and every vertex known in `reference` the camera sees
// (depth test) of the largest per-channel difference between its image colour and its reference
// colour; -1 when no camera sees a known vertex. A limb fitted to the wrong place shows what lies
// there (shirt, floor) instead of its own colour.
double ColourMismatch(const FrameTracker& tracker, const FrameObservation& observation, const Pose& pose,
                      const SurfaceColours& reference);

// Bilinear colour of a CV_32FC3 image at `pixel` and its derivative (3 x 2); false outside.
bool SampleColour(const cv::Mat& image, const Vec2d& pixel, Vec3d* colour,
                  Eigen::Matrix<double, 3, 2>* gradient);

}  // namespace vbc
