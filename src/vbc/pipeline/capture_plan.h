// The steps of `vbc studio capture` (capture.h): plan every sequence and the rig, then film a
// plan into a database folder. A sharded capture (capture_shard.cc) plans the whole run, so that
// every shard frames the same rig, and films its own sequences into its staging area.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/motion/motion.h"
#include "vbc/pipeline/capture.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct PlannedSequence {
  std::string name;
  std::string source;
  double direction_deg = 0;
  Motion truth;    // on the actor's skeleton, recentred, selected frames
  Motion tracked;  // truth + tracking noise
};

struct CapturePlan {
  double fps = 0;
  std::vector<PlannedSequence> sequences;  // every motion in every direction, in capture order
  std::vector<Camera> cameras;             // the rig, framed to the sequences' reach (presets)
};

// Checks the options, plans the sequences and the rig (InputError on bad motions or rigs).
CapturePlan PlanCapture(const CaptureOptions& options, const Actor& actor);
// Films `plan` into `folder` (created, or resumed when it holds the same capture).
CaptureSummary FilmCapture(const CaptureOptions& options, const Actor& actor, const CapturePlan& plan,
                           const std::filesystem::path& folder);
// Films this shard's sequences of `plan` into DB/shards/capture-I-of-N (shard.h).
CaptureSummary CaptureShard(const CaptureOptions& options, const Actor& actor, const CapturePlan& plan,
                            const std::filesystem::path& database_folder);
// The catalog's provenance of a capture (meta "provenance").
Json CaptureProvenance(const CaptureOptions& options, double fps, const std::vector<Camera>& cameras);

}  // namespace vbc
