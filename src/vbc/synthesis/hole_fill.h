// Hole filling from the other cameras of the match's database frame (paper §6; DESIGN.md §5.2):
// nearest first, only where pixels of the target silhouette are still missing, each warp
// colour-adjusted to what is already there by a linear colour transform fitted on a ring of
// overlap around the holes.
#pragma once

#include <string>
#include <vector>

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Fills canvas's holes inside canvas->want from up to body.fill_cameras of `others` (nearest
// first); stops when fewer pixels than a 500th of the silhouette (at least 16) are left, which
// F_static fills. `label` names the sources in the statistics.
void FillFromOtherCameras(const SynthContext& ctx, const TargetView& tv, const std::vector<SourceRef>& others,
                          const std::string& label, FrameCanvas* canvas);

}  // namespace vbc::synthesis
