// `vbc studio render`: ground truth for a query — the virtual studio's rendering of the query
// motion from the query camera (DESIGN.md §7), as RGBA PNG frames (alpha = the actor's coverage),
// exact masks and an mp4.
//
// Output folder: frame_000000.png ... (RGBA), masks/frame_000000.png (0/255), head_masks/
// frame_000000.png (0/255: the mask's pixels whose visible face is one of the actor's head facets,
// for the head metrics of `vbc eval`), backdrop/frame_000000.png (the empty set, BGR), video.mp4
// (BGR over the studio backdrop, even size), summary.json (frames, size, fps, timings, options).
// Frames are independent: any subset can be rendered, in any order, with identical results.
// The output folder is prepared as util/output_folder.h says: an earlier ground truth there is
// refused unless `overwrite` (which removes it first), another command's result always.
#pragma once

#include <filesystem>

#include "vbc/body/actor.h"
#include "vbc/query/query.h"
#include "vbc/studio/appearance.h"

namespace vbc {

struct GroundTruthOptions {
  StudioOptions studio;
  // Sensor noise in the truth; off by default (the truth should be the clean signal).
  bool sensor_noise = false;
  // Also encode video.mp4.
  bool write_video = true;
  // Also write backdrop/frame_XXXXXX.png: the empty studio seen by the target camera (the
  // background plate synthesis composites over, so results and truth share their background).
  bool write_backdrop = true;
  // Target frames to render, "a:b:step"; empty = all.
  std::string frames;
  // Folder relative paths in the query (its motion and joint map files) resolve against: the
  // query file's folder, as retrieval and synthesis do; empty = the current folder.
  std::filesystem::path query_dir;
  // Replace an earlier ground truth in the output folder (else it is refused).
  bool overwrite = false;
  bool quiet = false;
};

struct GroundTruthSummary {
  int frames = 0;
  int width = 0, height = 0;
  double fps = 0;
  double ms_per_frame = 0;
  bool camera_path_held = false;
  nlohmann::json ToJson() const;
};

GroundTruthSummary RenderGroundTruth(const GroundTruthOptions& options, const Actor& actor,
                                     const Query& query, const std::filesystem::path& out_dir);

}  // namespace vbc
