// summary.json's per-frame statistics of `vbc synth` (synth_command.h): the per-frame stats as
// JSON (a frame range of a sharded synthesis keeps them in frame_stats.json, for the assembly to
// summarize all frames as one run does), and their summary.
#pragma once

#include <filesystem>
#include <vector>

#include "vbc/synthesis/synth_result.h"
#include "vbc/util/json_io.h"

namespace vbc {

Json FrameStatsToJson(const FrameSynthStats& stats);
// InputError naming `source` when `json` is not FrameStatsToJson's shape.
FrameSynthStats FrameStatsFromJson(const Json& json, const std::string& source);

// stage_ms (per frame, summed over threads), holes, color_fits, blended_frames, filtered_frames
// and empty_frames of summary.json.
Json SummarizeFrameStats(const std::vector<FrameSynthStats>& stats);

}  // namespace vbc
