// Temporal filtering along the query surface (an addition to Xu et al. 2011, full mode only).
//
// Each synthesized frame is assembled independently: its warps, hole fills, colour fits and
// deghosting masks change a little from one frame to the next even within a sequence, so the
// actor's texture trembles. The query mesh says exactly where every visible surface point of
// frame t is in frame t + k: the pixel's facet and barycentrics, placed on the posed query mesh of
// frame t + k and projected by that frame's camera. The filter averages each actor pixel of frame
// t with its surface point's colour in the frames t - radius ... t + radius, where the point is
// visible there (its depth agrees with the z-buffer) and the colour is close (a bilateral gate, so
// a lighting change or a source switch is not smeared). The weights fall off with |k|.
//
// Texture that sticks to the surface is kept; what trembles is averaged away. Frame t depends on
// the unfiltered frames of its window only, so frames still render in any order and range with
// identical results.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct TemporalFilterOptions {
  // Frames on each side; 0 = off. Sample actor, Boxing orbit (full mode, 2026-12-18): radius 3
  // gave 22.54 dB and tDE 9.30, radius 15 23.03 dB and 8.76 (without: 21.77 and 11.25), 30 no
  // better than 15. Since each frame averages its match with the alternates (SynthOptions::
  // alternates), its sources disagree less, and a longer window with a tighter colour gate pays:
  // radius and sigma 25 with a gate of 60 against 15, 15 and 80 give 131_01 27.54 dB / tDE 6.32
  // against 27.42 / 6.43, the sample actor 25.78 / 5.97 against 25.74 / 5.98.
  int radius = 25;
  double sigma_frames = 25.0;     // temporal weight exp(-k^2 / (2 sigma^2))
  double sigma_color = 60.0;      // colour gate on the RMS channel difference, 8-bit levels
  double depth_tolerance_m = 0.02;  // a surface point is visible where it is this close to the z-buffer
  // Frames within `dense_radius` are all taps; farther ones only the even-numbered frames, each
  // weighing for two (40% less work with the defaults). Even frames, not every second offset, so
  // that neighbouring frames average the same far frames (alternating offsets flicker).
  int dense_radius = 4;
  // The filtered frame keeps its own detail finer than this (detail_transfer.h): the average's
  // low frequencies, the unfiltered frame's high ones, split by a Gaussian of this sigma, px;
  // 0 = the average as it is (the default: docs/results.md, "Sharp full mode"), [0, 16].
  double detail_px = 0;

  // Weight of frame s in the average for frame t (0 = not a tap): exp(-k^2 / (2 sigma^2)) with
  // k = s - t, doubled for the sparse taps beyond dense_radius; 1 for s = t. The window is
  // t - radius ... t + radius; with num_frames (> 0: the video's frame count) and shift_at_ends,
  // a window that the video's first or last frame cuts is shifted to keep 2 radius + 1 frames, so
  // the first and last frames are averaged over as many taps as the others (131_01: tDE 7.40 ->
  // 7.36, +0.04 dB; sample actor: 6.49 -> 6.48, +0.01 dB).
  double TapWeight(int t, int s) const;
  bool shift_at_ends = true;
  int num_frames = 0;  // set by the synthesizer

  void Check() const;  // InputError naming the field
  Json ToJson() const;
};

// The query mesh as one target frame sees it: what the filter needs to follow its surface.
struct TargetSurface {
  Camera camera;
  std::vector<Vec3f> cam_positions;    // posed query mesh in this camera's coordinates
  std::vector<Vec3f> irradiance;       // per vertex, linear RGB (lighting.h); relighting only, may be empty
  int width = 0, height = 0;
  std::vector<float> depth;            // camera z of the visible surface, +inf where empty
  std::vector<int32_t> face_id;        // -1 where empty
  std::vector<Vec2f> barycentrics;     // (b1, b2) of face_id
};

// The surface of a mesh posed at `world_positions` and rasterized by `camera` into `buffers`
// (with barycentrics): the vertices are transformed into the camera's coordinates once, and the
// depth, face ids and barycentrics are moved out of `buffers`. `irradiance` (optional, per vertex)
// is copied for relighting.
TargetSurface MakeTargetSurface(const Camera& camera, const std::vector<Vec3f>& world_positions,
                                RasterBuffers* buffers, const std::vector<Vec3f>* irradiance = nullptr);

// One unfiltered frame: the composite, its alpha and its surface.
struct FilterInput {
  int t = 0;
  const cv::Mat* bgr = nullptr;          // CV_8UC3
  const cv::Mat* alpha = nullptr;        // CV_8UC1
  const TargetSurface* surface = nullptr;
  // Optional, CV_8UC3: the background (with shadows) the actor was composited over. With it, the
  // centre's partly covered rim pixels keep their coverage: their actor colour is averaged and
  // composited again (sample actor, Boxing orbit, with an opaque silhouette inside: tDE 8.11 ->
  // 7.50, +0.26 dB). Without it, rim pixels are averaged as composites. With the centre's and a
  // neighbour's, the neighbour's partly covered samples (at least half covered) give their
  // actor colour too; without, only samples at least as opaque as the centre's pixel are taps.
  const cv::Mat* backdrop = nullptr;
};

// Filtered composite of `center` (CV_8UC3): pixels where the centre's alpha is > 0 are averaged
// with `window`'s frames (any order; the centre itself and frames that are not taps are ignored);
// those outside the query mesh's silhouette (within 8 px) follow the nearest silhouette pixel's
// surface point; other pixels are copied. `faces` are the query mesh's faces.
// `filtered_pixels` (optional) receives the number of pixels that had at least one neighbour.
// Where the centre's and a neighbour's surfaces carry irradiances, an actor pixel's tap is relit
// from its frame's pose to the centre's (in linear light, by the ratio of its surface point's
// interpolated irradiances, clamped to [1 / max_gain, max_gain]) before it is compared and
// averaged: as the actor turns, the shading of a surface point changes, and the average would
// otherwise lag behind it.
cv::Mat FilterAlongSurface(const TemporalFilterOptions& options, const std::vector<Vec3i>& faces,
                           const FilterInput& center, const std::vector<FilterInput>& window,
                           int* filtered_pixels = nullptr, float max_gain = 2.0f);

}  // namespace vbc
