#include "vbc/synthesis/color_match.h"

#include "vbc/synthesis/part_warp.h"
#include "vbc/synthesis/target_view.h"

namespace vbc::synthesis {

ColorTransform RunColorTransform(const SynthContext& ctx, int run_start) {
  {
    std::lock_guard lock(ctx.run_color_mutex);
    auto it = ctx.run_color.find(run_start);
    if (it != ctx.run_color.end()) return it->second;
  }
  ColorTransform transform;
  const PlanFrame& now = (*ctx.frames)[run_start];
  const PlanFrame& before = (*ctx.frames)[run_start - 1];
  const TargetView tv = PrepareTarget(ctx, run_start);
  const WarpOut a = Warp(ctx, tv, *ctx.sources->Load(now.match), tv.silhouette);
  const WarpOut b = Warp(ctx, tv, *ctx.sources->Load(before.match), tv.silhouette);
  const cv::Mat overlap = a.valid & b.valid;
  const ColorFitSummary fit = FitColorTransform(ctx.options.color_fit, a.bgr, b.bgr, overlap);
  if (fit.fitted) transform = fit.transform;
  std::lock_guard lock(ctx.run_color_mutex);
  ctx.run_color[run_start] = transform;
  return transform;
}

bool MatchRunColours(const SynthContext& ctx, FrameState* frame) {
  const ColorMatchOptions& o = ctx.options.color_match;
  const int t = frame->t, run_start = frame->plan->run_start;
  if (!o.enabled || run_start <= 0 || t - run_start >= o.frames) return false;
  const ColorTransform run = RunColorTransform(ctx, run_start);
  const double weight = 1.0 - static_cast<double>(t - run_start) / o.frames;
  ColorTransform faded;
  faded.A = Mat3d::Identity() + weight * (run.A - Mat3d::Identity());
  faded.b = weight * run.b;
  if (!faded.IsIdentity(1e-9)) faded.ApplyInPlace(frame->canvas.valid, &frame->canvas.acc);
  return true;
}

}  // namespace vbc::synthesis
