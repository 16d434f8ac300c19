// Temporal blending in transition windows (paper §6; DESIGN.md §5.6; full mode): the frame is
// synthesized from both sequences, the partner optionally aligned to the frame with DIS optical
// flow (TransitionOptions::flow, the paper's way), and blended with the plan's weight.
#pragma once

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Blends the plan's transition partner into frame->canvas; returns whether the frame is in a
// transition window (the stage ran).
bool BlendTransition(const SynthContext& ctx, FrameState* frame);

}  // namespace vbc::synthesis
