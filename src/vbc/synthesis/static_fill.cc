#include "vbc/synthesis/static_fill.h"

#include <opencv2/imgproc.hpp>

#include "vbc/synthesis/poisson.h"
#include "vbc/synthesis/static_texture.h"

namespace vbc::synthesis {

namespace {

// The pixels just outside `fill` across an occlusion edge of the target (another part that is not
// connected, or a depth jump, as deghosting defines them): their warped colours belong to another
// surface, so they are a free boundary of the Poisson blend, and a hole in the torso beside an arm
// is not shaded toward the arm's skin.
cv::Mat FreeRing(const SynthContext& ctx, const TargetView& tv, const cv::Mat& fill) {
  const int w = tv.view.width, h = tv.view.height;
  cv::Mat free_ring = cv::Mat::zeros(h, w, CV_8UC1);
  const cv::Rect holes_box = cv::boundingRect(fill);
  for (int y = holes_box.y; y < holes_box.y + holes_box.height; ++y) {
    for (int x = holes_box.x; x < holes_box.x + holes_box.width; ++x) {
      if (!fill.at<uint8_t>(y, x)) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx < 0 || ny < 0 || nx >= w || ny >= h || fill.at<uint8_t>(ny, nx)) continue;
        if (OcclusionEdge(tv.view, ctx.connected, ctx.options.sources.depth_edge_m, x, y, nx, ny))
          free_ring.at<uint8_t>(ny, nx) = 255;
      }
    }
  }
  return free_ring;
}

}  // namespace

bool PaintStatic(const SynthContext& ctx, FrameState* frame) {
  const TargetView& tv = frame->tv;
  FrameCanvas& canvas = frame->canvas;
  const cv::Mat holes = tv.silhouette & ~canvas.valid;
  cv::Mat static_valid;
  const cv::Mat fstatic = ctx.f_static->Render(ctx, tv, &static_valid);
  canvas.stats.static_pixels = cv::countNonZero(holes & static_valid);
  fstatic.copyTo(canvas.acc, static_valid);
  canvas.valid = static_valid.clone();
  canvas.stats.hole_pixels = cv::countNonZero(tv.silhouette & ~canvas.valid);
  return true;
}

bool FillHolesFromStatic(const SynthContext& ctx, FrameState* frame) {
  const TargetView& tv = frame->tv;
  FrameCanvas& canvas = frame->canvas;
  FrameSynthStats& stats = canvas.stats;
  cv::Mat& acc = canvas.acc;
  cv::Mat& valid = canvas.valid;
  const cv::Mat holes = tv.silhouette & ~valid;
  const cv::Mat edge_holes = (tv.coverage > 0) & ~tv.silhouette & ~valid;
  if (cv::countNonZero(holes) == 0 && cv::countNonZero(edge_holes) == 0) {
    stats.hole_pixels = 0;
    return true;
  }
  cv::Mat static_valid;
  const cv::Mat fstatic = ctx.f_static->Render(ctx, tv, &static_valid);
  stats.static_pixels = cv::countNonZero(holes & static_valid);
  // The partly covered pixels outside the silhouette (the mesh covers less than half of them).
  const cv::Mat edge_fill = edge_holes & static_valid;
  fstatic.copyTo(acc, edge_fill);
  valid.setTo(255, edge_fill);
  stats.static_edge_pixels = cv::countNonZero(edge_fill);
  if (stats.static_pixels > 0) {
    cv::Mat fill = holes & static_valid;
    if (ctx.options.f_static.poisson) {
      cv::Mat dest = acc.clone();
      fstatic.copyTo(dest, fill);
      // Destination outside the actor: F_static as well, so the Dirichlet values are surface colours.
      cv::Mat outside = ~valid & static_valid;
      fstatic.copyTo(dest, outside & ~fill);
      cv::Mat blended;
      PoissonBlend(PoissonOptions{}, fstatic, dest, fill, &blended, FreeRing(ctx, tv, fill));
      blended.copyTo(acc, fill);
    } else {
      fstatic.copyTo(acc, fill);
    }
    valid.setTo(255, fill);
  }
  stats.hole_pixels = cv::countNonZero(tv.silhouette & ~valid);
  return true;
}

}  // namespace vbc::synthesis
