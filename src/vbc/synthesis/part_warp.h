// Warp of a source view into the target, per body part (paper §6; DESIGN.md §5.3-5): constraint
// pairs p_i (projection of a well-spread constraint vertex of the part into the target) -> q_i
// (its projection into the source), over vertices visible in both views; a pixel uses only its own
// part's deformer; in a band along the boundary of two connected parts both deformers are
// evaluated (exactly, not on the grid) and their source positions blended by distance to the
// boundary, except across occlusion edges (a depth jump in the target). A warped pixel is kept only
// when the source pixel is foreground, carries the same part (or the neighbour in the band), is
// not ghosted, and (the surface check) shows the target's surface point. Colours are relit.
#pragma once

#include <opencv2/core.hpp>

#include "vbc/synthesis/source_views.h"
#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

// Warps `sv` into the target `tv` over the pixels of `want` (CV_8UC1).
WarpOut Warp(const SynthContext& ctx, const TargetView& tv, const SourceView& sv, const cv::Mat& want);

}  // namespace vbc::synthesis
