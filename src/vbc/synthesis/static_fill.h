// F_static's stages (paper §6; DESIGN.md §5.3): the whole actor in static mode; in the other
// modes the pixels of the target silhouette still empty, by Poisson blending (the hole's ring
// free across occlusion edges), and the partly covered pixels just outside the silhouette that no
// warp gave a colour, so the actor's edge keeps the mesh's coverage there instead of dropping to
// the background.
#pragma once

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Static mode: frame->canvas becomes F_static. Returns true (the stage ran).
bool PaintStatic(const SynthContext& ctx, FrameState* frame);

// Full and best-frame mode: F_static (rendered only when something is left to fill) into the
// holes. Returns true (the stage ran).
bool FillHolesFromStatic(const SynthContext& ctx, FrameState* frame);

}  // namespace vbc::synthesis
