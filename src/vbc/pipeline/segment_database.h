// `vbc db segment`: foreground masks for a database's images (DESIGN.md §10 item 2), stored in
// place of the masks it has (an imported capture's all-255 masks, or an earlier segmentation).
//
// Per camera, the background plate is, in order: the one given (--background DIR, stored into the
// database), the one the database holds (plates/, e.g. a studio capture's), or the temporal median
// of frames spread over the sequences segmented. When the database holds tracked poses, the
// tracked mesh projected into each camera is the shape prior (segment_view.h step 3), so that
// segment -> track -> segment -> track converges; the summary reports how much the masks changed.
// Before any tracking, a sequence whose 2D keypoints the database keeps (vbc db import
// --keypoints) gets the keypoints' region of the actor as prior, and its median plate leaves the
// people out (keypoint_regions.h).
// Each mask is written atomically; the per-sequence record (segmentation_sequences) is written
// once the sequence is done, so a killed run is redone by running it again. With --shard I/N only
// sequences I, I+N, ... are segmented, into DB/shards/segment-I-of-N (segment_shard.cc), and a
// rerun of the shard resumes after its finished sequences; `vbc db merge DB` folds the shards in.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/database/shard.h"
#include "vbc/segmentation/segment_view.h"

namespace vbc {

enum class PriorMode { kAuto, kOn, kOff };
const char* PriorModeName(PriorMode mode);  // "auto", "on", "off"
// Throws InputError listing the accepted names.
PriorMode PriorModeFromName(const std::string& name);

struct SegmentDatabaseOptions {
  // Folder of clean plates, one per camera: <camera>.png (or .jpg, .jpeg, .bmp, .tif), or a
  // folder <camera>/ of plate images whose median is taken. Empty = the database's plates, else
  // a temporal median.
  std::filesystem::path background;
  // Sequences to segment (names); empty = all.
  std::vector<std::string> sequences;
  // The tracked mesh as shape prior: auto = when every frame segmented has a tracked pose (else
  // the kept keypoints' region, when there are keypoints), on = required (InputError otherwise),
  // off = never (neither).
  PriorMode prior = PriorMode::kAuto;
  // The actor the tracked poses belong to (.glb); empty = the database's actor.glb.
  std::filesystem::path actor_file;
  // Frames per camera the temporal median is taken over (spread over the sequences), >= 3.
  int median_frames = 31;
  SegmentationOptions segmentation;
  // --shard I/N: segment only sequences I, I+N, ... of the run's (--sequences, else all, in the
  // database's order) into DB/shards/segment-I-of-N (a copy of the catalog beside links to DB's
  // files, its own masks and given plates; shard.h); `vbc db merge DB` folds the shards in. The
  // plates and the prior are decided over all the run's sequences, as without shards, and the
  // main light is estimated at the merge (main_light.h). Not sharded by default.
  ShardSpec shard;
  bool quiet = false;  // no progress bar
  void Check() const;
};

struct SequenceSegmentSummary {
  std::string name;
  int frames = 0;
  bool used_prior = false;
  std::string prior = "none";      // "mesh", "keypoints" (views without keypoints: none) or "none"
  double mean_foreground = 0;      // mean fraction of an image that is foreground
  double mean_noise_sigma = 0;     // of the images against their plates, 8-bit levels
  double mean_change_iou = 0;      // IoU of each new mask with the mask it replaced
  std::vector<std::string> cameras_without_actor;  // cameras whose masks came out empty throughout
  double seconds = 0;
  nlohmann::json ToJson() const;
};

struct SegmentDatabaseSummary {
  std::string plates;  // "given", "stored", "median" or "median-keypoints" (the people left out)
  std::vector<SequenceSegmentSummary> sequences;
  // With the prior: the main light's direction estimated from the actor's shadows
  // (shadow_light.h: direction, time_steps, spread_deg, floor_y), also in each sequence's record.
  nlohmann::json main_light = nlohmann::json::object();
  // A shard's sequences its earlier, interrupted run had segmented (a rerun resumes after them).
  int already_segmented = 0;
  double seconds = 0;
  std::string ToText() const;
  nlohmann::json ToJson() const;
};

SegmentDatabaseSummary SegmentDatabase(const SegmentDatabaseOptions& options,
                                       const std::filesystem::path& database);

// SegmentDatabase of one shard (options.shard; segment_shard.cc).
SegmentDatabaseSummary SegmentShard(const SegmentDatabaseOptions& options, const std::filesystem::path& database);

}  // namespace vbc
