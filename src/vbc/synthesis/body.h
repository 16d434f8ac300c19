// The body (paper §6; DESIGN.md §5.2): the match's warp where nothing (the head) filled the pixel
// yet, fused with the alternates' warps (alternates.h), then the other cameras into what is still
// missing (hole_fill.h).
#pragma once

#include <string>
#include <vector>

#include "vbc/synthesis/part_warp.h"
#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

struct BodySources {
  SourceRef match;
  std::vector<SourceRef> others;            // other cameras of the match's frame, nearest first
  const WarpOut* match_warp = nullptr;      // the match's warp over canvas->want, or null: warped here
  const std::vector<WarpOut>* alternates = nullptr;  // the alternates' warps, or null
  std::string label;                        // names the sources in the statistics
};

// Paints the body into `canvas` over canvas->want; canvas->ghost_mask becomes the match's
// deghosted pixels and the statistics count them.
void PaintBody(const SynthContext& ctx, const TargetView& tv, const BodySources& sources, FrameCanvas* canvas);

}  // namespace vbc::synthesis
