// Colour matching of runs (paper §6; DESIGN.md §5.6; full mode): a new sequence (or
// frame-to-sequence hold) is colour-matched to the source of the previous target frame, the
// correction fading out over ColorMatchOptions::frames.
#pragma once

#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// The colour transform from the match of the run starting at target frame `run_start` (> 0) to
// the match of the frame before, fitted on their warps of the silhouette of `run_start`; cached in
// ctx (deterministic: it depends on the plan only). Thread-safe.
ColorTransform RunColorTransform(const SynthContext& ctx, int run_start);

// Applies the fading run transform to frame->canvas within the first frames of a run; returns
// whether the frame is in that window (the stage ran).
bool MatchRunColours(const SynthContext& ctx, FrameState* frame);

}  // namespace vbc::synthesis
