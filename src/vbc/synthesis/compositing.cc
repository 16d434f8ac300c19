#include "vbc/synthesis/compositing.h"

#include <memory>

#include <opencv2/imgproc.hpp>

#include "vbc/synthesis/ground_shadows.h"

namespace vbc::synthesis {

namespace {

// The composite of frame->canvas with alpha `alpha` into frame->result.
void CompositeWithAlpha(const SynthContext& ctx, const cv::Mat& alpha, FrameState* frame) {
  const SynthOptions& o = ctx.options;
  const TargetView& tv = frame->tv;
  const FrameCanvas& canvas = frame->canvas;
  FrameSynthResult& result = frame->result;
  const int w = tv.view.width, h = tv.view.height;
  const cv::Mat shadow = GroundShadows(o.shadows, o.scene, ctx.shadow_caster, tv.view);
  result.bgr.create(h, w, CV_8UC3);
  if (frame->keep_filter_inputs) result.backdrop.create(h, w, CV_8UC3);  // the filter needs it
  for (int y = 0; y < h; ++y) {
    const cv::Vec3b* b = frame->background.ptr<cv::Vec3b>(y);
    const cv::Vec3b* a = canvas.acc.ptr<cv::Vec3b>(y);
    const uint8_t* al = alpha.ptr<uint8_t>(y);
    const uint8_t* va = canvas.valid.ptr<uint8_t>(y);
    const float* sh = shadow.ptr<float>(y);
    cv::Vec3b* out = result.bgr.ptr<cv::Vec3b>(y);
    cv::Vec3b* back = result.backdrop.empty() ? nullptr : result.backdrop.ptr<cv::Vec3b>(y);
    for (int x = 0; x < w; ++x) {
      const float dark = 1.0f - static_cast<float>(o.shadows.strength) * sh[x];
      const float av = va[x] ? al[x] / 255.0f : 0.0f;
      for (int c = 0; c < 3; ++c) {
        const float backdrop = dark * b[x][c];  // the background under the shadows
        out[x][c] = cv::saturate_cast<uint8_t>(av * a[x][c] + (1 - av) * backdrop);
        if (back) back[x][c] = cv::saturate_cast<uint8_t>(backdrop);
      }
    }
  }
  result.alpha = alpha;
  if (o.debug_layers) {
    result.debug_sources = canvas.debug_sources;
    result.debug_holes = tv.silhouette & ~canvas.valid;
    result.debug_ignored = canvas.ghost_mask;
  }
  if (frame->keep_filter_inputs) {
    result.surface = std::make_shared<const TargetSurface>(
        MakeTargetSurface(tv.view.camera, tv.view.positions, &frame->tv.view.buffers, &tv.view.irradiance));
  }
}

}  // namespace

cv::Mat ActorAlpha(const AlphaOptions& options, const TargetView& tv, const FrameCanvas& canvas, bool band) {
  cv::Mat alpha = tv.coverage.clone();
  if (band && (options.band_px > 0 || options.band_inside_px > 0)) {
    auto disc = [](int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); };
    cv::Mat inner = tv.silhouette.clone(), outer = tv.silhouette.clone();
    if (options.band_inside_px > 0) cv::erode(tv.silhouette, inner, disc(options.band_inside_px));
    if (options.band_px > 0) cv::dilate(tv.silhouette, outer, disc(options.band_px));
    const cv::Mat in_band = outer & ~inner & canvas.valid;
    // Outside the silhouette: the mesh's partial coverage, or more where the sources show what the
    // mesh lacks; inside (band_inside_px): the warped masks.
    cv::Mat band_alpha = cv::max(canvas.alpha_warp, tv.coverage);
    canvas.alpha_warp.copyTo(band_alpha, tv.silhouette);
    band_alpha.copyTo(alpha, in_band);
    alpha.setTo(0, ~outer);
  }
  // Pixels the actor should cover but nothing filled: background shows (counted as holes).
  alpha.setTo(0, ~canvas.valid);
  return alpha;
}

bool Composite(const SynthContext& ctx, FrameState* frame) {
  CompositeWithAlpha(ctx, ActorAlpha(ctx.options.alpha, frame->tv, frame->canvas, true), frame);
  return true;
}

bool CompositeStatic(const SynthContext& ctx, FrameState* frame) {
  CompositeWithAlpha(ctx, ActorAlpha(ctx.options.alpha, frame->tv, frame->canvas, false), frame);
  return true;
}

}  // namespace vbc::synthesis
