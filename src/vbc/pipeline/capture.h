// `vbc studio capture`: the virtual studio films an actor into a multi-view database, exactly as a
// real capture would arrive (images, masks, calibration, tracked poses), plus the precomputed
// retrieval data per frame-view (registered joints and camera centre, facet visibility).
//
// Sequences are (motion, direction) pairs named "<motion>_dir<deg>". Each sequence is recentred
// so its mean root position is over the studio's centre, and by default performed in place. Frames are written one transaction
// each, after their files, so a killed capture resumes where it stopped: rerun the same command
// and only the missing frames are rendered (frames already stored are skipped; the result is
// identical to an uninterrupted run because every pixel's noise is keyed by camera and frame).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/database/image_store.h"
#include "vbc/database/shard.h"
#include "vbc/pipeline/tracking_noise.h"
#include "vbc/studio/appearance.h"

namespace vbc {

struct CaptureOptions {
  // Rig preset (small8, paper12) or a calibration file/folder.
  std::string rig = "small8";
  // Motion specs: "builtin:all", "builtin:<name>" or motion files (BVH, FBX, glTF).
  std::vector<std::string> motions = {"builtin:all"};
  // JSON joint map for motion files with unknown joint names (empty = none).
  std::filesystem::path joint_map_file;
  // Each motion performed facing this many directions (0, 360/N, ...); 1..36.
  int directions = 1;
  // Frames per sequence: "N" = the first N frames, "a:b:step" = a range, "" = all.
  std::string frames;
  // Capture frame rate; 0 = the rig's (paper12: 45 fps).
  double fps = 0;
  // Image size of a preset rig's cameras, pixels; 0 x 0 = the preset's (paper12: 1296 x 972). The
  // field of view stays: the intrinsics are scaled (e.g. paper12 at 648 x 486 to save time and
  // disk). Both > 0 or both 0; only for presets (a calibration file keeps its sizes).
  int width = 0, height = 0;
  // Perform locomotion in place (a treadmill): the root's average horizontal velocity is removed,
  // so walks and runs stay in the middle of the studio at full resolution. Registered poses (what
  // retrieval uses) do not change; only the root's drift over the floor does.
  bool in_place = true;
  // Store no tracked poses (nor retrieval data): images, masks, calibration and the true poses
  // (for measuring a tracker) only, as a real studio would deliver them; `vbc track` tracks it.
  bool untracked = false;
  TrackingNoiseOptions noise;
  StudioOptions studio;
  ImageStoreOptions images;
  bool quiet = false;  // no progress bar
  // --shard I/N: film only the sequences whose number (in capture order, 0-based) is I modulo N,
  // into DB/shards/capture-I-of-N (shard.h); `vbc db merge DB` folds the shards into DB. Every
  // shard plans the whole run, so the rig is framed alike. Not sharded by default.
  ShardSpec shard;
  void Check() const;
};

struct CaptureSummary {
  int sequences = 0;
  int frames_total = 0;
  int frames_written = 0;
  int frames_skipped = 0;  // already in the database (resume)
  int64_t images_written = 0;
  double seconds = 0;
  double render_seconds = 0;
  double images_per_second = 0;  // written images / wall seconds
  double mean_tracking_error_m = 0;
  std::string ToText() const;
  nlohmann::json ToJson() const;
};

CaptureSummary CaptureDatabase(const CaptureOptions& options, const Actor& actor,
                               const std::filesystem::path& database_folder);

}  // namespace vbc
