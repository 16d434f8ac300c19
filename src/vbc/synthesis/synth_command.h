// `vbc synth`: plan.json -> the target video.
//
// Output folder (util/output_folder.h): refused when it is, or is inside, the database or the
// background plates' folder, or holds another command's result; an earlier synth result there is
// refused unless `overwrite`, which removes it first (frames, video.mp4, summary.json, debug/).
// Relative `database` and `query` paths in the plan resolve against the plan's folder.
//
// Output folder: frame_XXXXXX.png (RGBA: the composite over the background, alpha = the actor),
// video.mp4 (the composite of the rendered frames, even size), summary.json
// (frames, mode, ms_per_frame, stage_ms per stage, hole statistics per source, blended_frames,
// options), and with --debug debug/sources_XXXXXX.png (which source each pixel came from),
// debug/holes_XXXXXX.png, debug/ignored_XXXXXX.png (target pixels whose source pixel deghosting
// ignored).
#pragma once

#include <filesystem>
#include <string>

#include "vbc/database/shard.h"
#include "vbc/synthesis/synth.h"

namespace vbc {

struct SynthCommandOptions {
  std::filesystem::path plan;
  std::filesystem::path database;  // empty = the plan's
  std::filesystem::path actor;     // empty = DB/actor.glb
  std::filesystem::path output;
  // Background plate: empty (options' colour), an image of the target size, a folder of
  // frame_XXXXXX.png per target frame (e.g. the ground truth's backdrop/), or a colour "#rrggbb".
  std::string background;
  std::string frames;  // "a:b:step" of the target frames; empty = all
  SynthOptions synth;
  // synth.scene.light_dir was given by the user; otherwise the main light and the floor height
  // `vbc db segment` estimated from the database's shadows are used when the database has them
  // (else the options' defaults).
  bool shadow_light_given = false;
  // synth.scene.background_color was given by the user (else, without a background plate, the
  // colour of the database's plates or background is used).
  bool background_color_given = false;
  int threads = 0;
  bool write_video = true;
  // Replace an earlier synth result in `output` (else it is refused).
  bool overwrite = false;
  // Cache the fitted studio lighting in the database (DB/lighting.json), for every plan of it; by
  // default it is cached beside the plan (lighting.json) and the database is only read.
  bool cache_lighting = false;
  bool quiet = false;
  // --shard I/N: the I-th of N contiguous blocks of the frames, into OUT/shards/frames-I-of-N
  // (synth_shards.h); `vbc synth --assemble OUT` makes the video and summary of all blocks.
  ShardSpec shard;
};

// The checks RunSynth makes of the output folder for a synthesis from `db_folder`
// (CheckOutputFolder), for `vbc run` to make before its retrieval.
void CheckSynthOutput(const SynthCommandOptions& options, const std::filesystem::path& db_folder);

// Runs synthesis; returns summary.json's content.
Json RunSynth(const SynthCommandOptions& options);

}  // namespace vbc
