// The steps of `vbc db segment` (segment_database.h), shared by a whole run and a shard of one
// (segment_shard.cc): the run is prepared once over all its sequences (their prior, the plates),
// so that a shard segments its sequences exactly as the whole run would; then each sequence is
// segmented on its own, its record written last.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/keypoint_regions.h"
#include "vbc/pipeline/segment_database.h"
#include "vbc/util/progress.h"

namespace vbc {

// What a run decided for all its sequences.
struct SegmentRun {
  std::vector<SequenceInfo> sequences;  // the run's (--sequences, else all), in the database's order
  bool use_prior = false;               // the tracked mesh as shape prior
  bool keypoints_prior = false;         // without it, the kept keypoints' region (--prior auto)
  std::optional<Actor> actor;           // with use_prior
  std::map<int, KeypointRegions> regions;  // sequence id -> the keypoints the database keeps
  std::string plates_source;            // "given", "stored", "median", "median-keypoints"
  std::vector<cv::Mat> plates;          // per camera
  std::vector<cv::Mat> unknown_plate;   // per camera: where a median plate never saw past the people
  SegmentationOptions segmentation;     // the options, adjusted to the plates
};

// Checks the run's sequences (all complete), decides the prior, loads the keypoints and makes the
// plates (given plates are stored into `db`). InputError naming the database and the problem.
SegmentRun PrepareSegmentRun(const SegmentDatabaseOptions& options, Database* db);

// Segments sequence `s` of the run: its masks into `db` (each atomically), the change against the
// masks of `previous` (`db` itself, or the database a shard stages), then its record
// (segmentation_sequences: plates, summary and, with the tracked mesh, the shadows' votes for the
// main light, main_light.h). Deterministic: the same inputs give the same masks and record
// (but its seconds) in any process.
SequenceSegmentSummary SegmentSequence(const SegmentRun& run, const SequenceInfo& s, const Database& previous,
                                       Database* db, ProgressBar* progress);

}  // namespace vbc
