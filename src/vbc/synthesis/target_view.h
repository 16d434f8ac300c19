// The target view of a frame: the query mesh posed and rasterized in the target camera (depth,
// facets, body-part labels, barycentrics, coverage), its labels extended a few pixels outside the
// silhouette so the warps also cover the soft boundary (alpha), the band along the boundary of two
// connected parts where their warps are blended, and the constraint vertices it sees.
#pragma once

#include "vbc/synthesis/synth_context.h"

namespace vbc::synthesis {

TargetView PrepareTarget(const SynthContext& ctx, int t);

}  // namespace vbc::synthesis
