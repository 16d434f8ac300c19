#include "vbc/synthesis/body.h"

#include <optional>

#include "vbc/synthesis/alternates.h"
#include "vbc/synthesis/hole_fill.h"

namespace vbc::synthesis {

void PaintBody(const SynthContext& ctx, const TargetView& tv, const BodySources& sources, FrameCanvas* canvas) {
  // The match's warp over `want`, unless the caller has it already.
  std::optional<WarpOut> warped;
  if (sources.match_warp == nullptr) warped.emplace(Warp(ctx, tv, *ctx.sources->Load(sources.match), canvas->want));
  const WarpOut& m = sources.match_warp ? *sources.match_warp : *warped;
  canvas->stats.ghost_pixels += m.ghost_pixels;
  canvas->ghost_mask = m.ghost;
  const cv::Mat take = m.valid & canvas->want & ~canvas->valid;
  m.bgr.copyTo(canvas->acc, take);
  m.alpha.copyTo(canvas->alpha_warp, take);
  canvas->valid.setTo(255, take);
  canvas->stats.filled_by.push_back({sources.label + ":match", cv::countNonZero(take)});
  if (!canvas->debug_sources.empty()) canvas->debug_sources.setTo(cv::Scalar(60, 180, 60), take);
  if (sources.alternates && !sources.alternates->empty()) FuseAlternates(tv, *sources.alternates, take, sources.label, canvas);
  FillFromOtherCameras(ctx, tv, sources.others, sources.label, canvas);
}

}  // namespace vbc::synthesis
