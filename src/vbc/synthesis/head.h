// The head first, from the plan's head source (paper §6; DESIGN.md §5.1; full mode): the single
// database frame-view whose face facets are most visible, used when the target sees the face
// (HeadOptions::face_share), colour-fitted to the match's warp of the same region.
#pragma once

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Share of the target's head pixels that show face facets (1 when head.face_share <= 0).
double FaceShare(const SynthContext& ctx, const TargetView& tv);

// Paints the head into frame->canvas when the plan has a head source other than the match;
// returns whether it had one (the stage ran).
bool PaintHead(const SynthContext& ctx, FrameState* frame);

}  // namespace vbc::synthesis
