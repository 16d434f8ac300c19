// `vbc demo`: the whole method on the embedded default, from nothing but Debian's assimp-testmodels
// (DESIGN.md §8). In order, each step writing into the output folder:
//   1. sample.glb        the sample actor (MakeHuman base mesh + vbc's joints, outfit, skinning);
//   2. db/               the virtual studio films it (rig small8) doing vbc's built-in basic motions
//                        facing `directions` directions (resumable: a rerun finishes a capture);
//   3. query.json        Boxing_Toes.bvh at 30 fps from an orbiting camera the rig never had;
//   4. ground_truth/     the studio's rendering of the query (the truth; its backdrop/ plates);
//   5. plan.json, plan.png   retrieval (paper §5) and its timeline;
//   6. full/, static/, best-frame/   synthesis in the three modes over the backdrop plates;
//   7. eval/             PSNR, SSIM, detail ratio, FLIP, head metrics, tOF, tDE of each mode
//                        against the truth;
//   8. video.mp4 (the full result), compare.mp4 (truth | full | static | best-frame, labelled),
//      report.html (vbc report), summary.json (what was run, the metrics, the timings).
// Progress is printed per step; the metrics table and where everything is at the end.
#pragma once

#include <filesystem>
#include <string>

#include "vbc/util/json_io.h"

namespace vbc {

struct DemoOptions {
  std::filesystem::path output = "demo";
  // Database: frames per basic motion (at the rig's 30 fps) and directions each is performed in.
  int database_frames = 40;
  int directions = 2;
  // Target frames of the query (Boxing_Toes at 30 fps from frame 0); >= 2.
  int query_frames = 90;
  // The query motion and the mesh of the sample actor (Debian's assimp-testmodels).
  std::filesystem::path query_motion = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";
  std::filesystem::path sample_mesh = "/usr/share/assimp/models/Collada/human.zae";
  int threads = 0;  // 0 = all cores
  bool quiet = false;

  // Throws InputError naming the field, its value and the rule it breaks (and missing inputs).
  void Check() const;
};

// Runs the demo; returns summary.json's content (also written to output/summary.json).
Json RunDemo(const DemoOptions& options);

}  // namespace vbc
