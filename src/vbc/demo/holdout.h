// `vbc eval holdout`: vbc judged on a camera it never saw (DESIGN.md §10 item 5), the protocol of
// the novel-view literature on real pixels. In the output folder, step by step:
//   1. source_db/     the database without camera C (and without the held-out time steps with
//                     --holdout-frames): retrieval and synthesis cannot read C's pixels;
//   2. truth/         C's images of the query frames as RGBA (alpha = C's mask), masks/, and
//                     backdrop/ (C's plate, or the temporal median of C's query frames: the
//                     background only, what synthesis composites over), undistorted when C has
//                     lens distortion;
//   3. query.json, query_motion.bvh   the database's own tracked poses of the sequence, seen from
//                     C's calibration (undistorted);
//   4. plan.json      retrieval from source_db;
//   5. full/, static/, best-frame/   synthesis in the three modes over truth/backdrop;
//   6. eval/          PSNR, SSIM, detail ratio, FLIP, tOF, tDE of each mode against C's images
//                     (`vbc eval`'s formats; no head metrics: C's images have no head masks);
//   7. report.html, summary.json (the metrics plus each mode's alpha IoU with C's masks).
#pragma once

#include <filesystem>
#include <string>

#include "vbc/util/json_io.h"

namespace vbc {

struct HoldoutOptions {
  std::filesystem::path database;
  std::string camera;          // the held-out camera's name
  std::string sequence;        // the query's sequence; empty = the first
  std::string frames;          // query frames a:b of the sequence; empty = the held-out frames, else all
  std::string holdout_frames;  // a:b removed from the database for every camera (novel pose); empty = none
  std::filesystem::path output;
  int threads = 0;
  bool quiet = false;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// Runs the held-out evaluation; returns summary.json's content (also written to output/).
Json RunHoldout(const HoldoutOptions& options);

}  // namespace vbc
