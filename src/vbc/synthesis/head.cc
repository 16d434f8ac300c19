#include "vbc/synthesis/head.h"

#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/part_warp.h"

namespace vbc::synthesis {

double FaceShare(const SynthContext& ctx, const TargetView& tv) {
  if (ctx.options.head.face_share <= 0) return 1;
  int head = 0, face = 0;
  for (size_t i = 0; i < tv.view.buffers.face_id.size(); ++i) {
    const int f = tv.view.buffers.face_id[i];
    if (f < 0 || ctx.actor->face_parts[f] != static_cast<uint8_t>(BodyPart::kHead)) continue;
    ++head;
    face += ctx.is_face_facet[f];
  }
  return head == 0 ? 0 : static_cast<double>(face) / head;
}

bool PaintHead(const SynthContext& ctx, FrameState* frame) {
  const SynthOptions& o = ctx.options;
  const PlanFrame& pf = *frame->plan;
  if (!o.head.enabled || !pf.head || *pf.head == frame->match) return false;
  const TargetView& tv = frame->tv;
  FrameCanvas& canvas = frame->canvas;
  const cv::Mat head_want = tv.ext_label == static_cast<uint8_t>(BodyPart::kHead);
  if (cv::countNonZero(head_want) == 0 || FaceShare(ctx, tv) < o.head.face_share) return true;
  WarpOut head = Warp(ctx, tv, *ctx.sources->Load(*pf.head), head_want);
  // Keep the head consistent with the body: fit it to the match's warp of the same region.
  const WarpOut& match_warp = frame->match_warp;
  if (o.body.color_adjust) {
    const ColorFitSummary fit = FitColorTransform(o.color_fit, head.bgr, match_warp.bgr, head.valid & match_warp.valid);
    if (fit.fitted) fit.transform.ApplyInPlace(head.valid, &head.bgr);
    Json j = fit.ToJson();
    j["source"] = "head";
    canvas.stats.color_fits.push_back(j);
  }
  head.bgr.copyTo(canvas.acc, head.valid);
  head.alpha.copyTo(canvas.alpha_warp, head.valid);
  canvas.valid.setTo(255, head.valid);
  canvas.stats.filled_by.push_back({"head", cv::countNonZero(head.valid)});
  if (!canvas.debug_sources.empty()) canvas.debug_sources.setTo(cv::Scalar(200, 80, 200), head.valid);
  return true;
}

}  // namespace vbc::synthesis
