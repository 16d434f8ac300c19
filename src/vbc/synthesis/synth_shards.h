// Sharded synthesis (DESIGN.md §9, issue 27). `vbc synth ... --shard I/N -o OUT` synthesizes the
// I-th of N contiguous blocks of the target frames (of --frames, default all) into
// OUT/shards/frames-I-of-N/: its frame_XXXXXX.png (and debug/), frame_stats.json (the per-frame
// statistics) and summary.json (with "shard": index, count, frames, all_frames, fps), no video.
// Each frame is the one a single run writes, byte for byte: a block synthesizes the temporal
// filter's window around it too (Synthesizer::SynthesizeFrames). `vbc synth --assemble OUT`
// checks that all N blocks exist, are complete and of the same run, then links their frames into
// OUT and writes video.mp4 and summary.json as a single run does (summary.json last; the output
// folder guard of util/output_folder.h applies), and removes OUT/shards.
#pragma once

#include <filesystem>
#include <vector>

#include "vbc/database/shard.h"
#include "vbc/util/json_io.h"

namespace vbc {

inline constexpr const char* kFrameStatsFileName = "frame_stats.json";

// OUT/shards/frames-I-of-N.
std::filesystem::path SynthShardFolder(const std::filesystem::path& output, const ShardSpec& spec);

// The I-th of N contiguous blocks of `frames` (frames[I*n/N, (I+1)*n/N)); empty when n < N for
// some blocks.
std::vector<int> FrameBlock(const std::vector<int>& frames, const ShardSpec& spec);

struct AssembleOptions {
  std::filesystem::path output;  // OUT of the shards' runs
  bool write_video = true;
  bool overwrite = false;     // replace an earlier result in OUT
  bool keep_shards = false;   // leave OUT/shards in place
};

// Returns summary.json's content. InputError naming the block's folder when a block is missing,
// incomplete (killed: rerun it) or of another run (plan, database, mode, options, frames, N).
Json AssembleSynth(const AssembleOptions& options);

}  // namespace vbc
