// Alpha and compositing (paper §6; DESIGN.md §5.7): alpha from the query mesh's coverage and, in
// a band around the silhouette (AlphaOptions), from the warped source masks; soft ground shadows
// (ground_shadows.h) darken the background plate; the actor over it.
#pragma once

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// The actor's alpha (CV_8UC1): the query mesh's coverage; with `band`, in the alpha band the
// warped source masks (canvas.alpha_warp) where they show what the mesh lacks; 0 where canvas has
// no colour (holes show the background).
cv::Mat ActorAlpha(const AlphaOptions& options, const TargetView& tv, const FrameCanvas& canvas, bool band);

// frame->result from frame->canvas: the composite over the background with the ground shadows,
// the alpha (with the band from the warps: Composite; the coverage alone: CompositeStatic), the
// debug layers and, for the temporal filter, the surface and the backdrop. Return true.
bool Composite(const SynthContext& ctx, FrameState* frame);
bool CompositeStatic(const SynthContext& ctx, FrameState* frame);

}  // namespace vbc::synthesis
