// `vbc track --shard I/N` (track_database.h, shard.h).
#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/database/shard.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Everything a tracking's result depends on beyond the database and the actor.
Json TrackSettings(const TrackDatabaseOptions& o) {
  return {{"keypoints", o.keypoints_dir.string()}, {"keypoint_model", o.keypoint_model},
          {"markers", o.markers_file.string()},    {"markers_up", o.markers_up},
          {"markers_only", o.markers_only},        {"replace", o.replace},
          {"outer_iterations", o.tracker.outer_iterations},
          {"flow_points", o.tracker.flow_points_per_camera},
          {"image_scale", o.tracker.image_scale},  {"recover_iou", o.tracker.recover_iou},
          {"backward_pass", o.tracker.backward_pass}};
}

}  // namespace

TrackDatabaseSummary TrackShard(const TrackDatabaseOptions& options, const fs::path& folder) {
  TrackDatabaseOptions shard_options = options;
  shard_options.shard = {};
  shard_options.actor_file = NonDefaultActor(options.actor_file, folder);  // DB's actor.glb is the default
  const ShardManifest manifest = DatabaseShardManifest(ShardKind::kTrack, options.shard, folder, options.sequences,
                                                       shard_options.actor_file, TrackSettings(options));

  const fs::path staging = ShardFolder(folder, ShardKind::kTrack, options.shard);
  BeginShard(staging, manifest);
  StageDatabaseCopy(folder, staging);
  VBC_LOG_INFO("shard {}: {} of {} sequences into {}", options.shard.ToString(), manifest.owned.size(),
               manifest.sequences.size(), staging.string());
  TrackDatabaseSummary summary;
  if (!manifest.owned.empty()) {
    shard_options.sequences = manifest.owned;
    summary = TrackDatabase(shard_options, staging);
  }
  FinishShard(staging);
  return summary;
}

}  // namespace vbc
