// `vbc db segment --shard I/N` (segment_database.h, segment_run.h, shard.h).
#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "vbc/database/catalog.h"
#include "vbc/database/shard.h"
#include "vbc/pipeline/segment_database.h"
#include "vbc/pipeline/segment_run.h"
#include "vbc/util/logging.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Everything a segmentation's result depends on beyond the database and the actor.
Json SegmentSettings(const SegmentDatabaseOptions& o) {
  const SubtractionOptions& b = o.segmentation.subtraction;
  return {{"background", o.background.string()},
          {"prior", PriorModeName(o.prior)},
          {"median_frames", o.median_frames},
          {"noise_sigma", b.noise_sigma},
          {"min_noise_sigma", b.min_noise_sigma},
          {"threshold_sigmas", b.threshold_sigmas},
          {"shadow_brightness", {b.shadow_min_brightness, b.shadow_max_brightness}},
          {"shadow_max_chroma", b.shadow_max_chroma},
          {"shadow_noise_sigmas", b.shadow_noise_sigmas},
          {"suppress_shadows", b.suppress_shadows},
          {"suppress_highlights", b.suppress_highlights}};
}

// What the shard writes besides rows: its sequences' masks, and the plates when given.
StageOptions SegmentStaging(const ShardManifest& manifest) {
  StageOptions stage;
  stage.written_folders.push_back("plates");
  for (const std::string& name : manifest.owned) stage.written_folders.push_back(fs::path("masks") / name);
  stage.unsegmented = manifest.owned;
  return stage;
}

}  // namespace

SegmentDatabaseSummary SegmentShard(const SegmentDatabaseOptions& options, const fs::path& folder) {
  Timer timer;
  SegmentDatabaseOptions shard_options = options;
  shard_options.shard = {};
  shard_options.actor_file = NonDefaultActor(options.actor_file, folder);  // DB's actor.glb is the default
  const ShardManifest manifest = DatabaseShardManifest(ShardKind::kSegment, options.shard, folder, options.sequences,
                                                       shard_options.actor_file, SegmentSettings(shard_options));
  // The database as it is: the shard reads it, never writes it (its masks stay the old ones until
  // the merge).
  const Database original = Database::Open(folder, /*read_only=*/true);

  const fs::path staging = ShardFolder(folder, ShardKind::kSegment, options.shard);
  BeginShard(staging, manifest);
  StageDatabaseCopy(folder, staging, SegmentStaging(manifest));
  VBC_LOG_INFO("shard {}: {} of {} sequences into {}", options.shard.ToString(), manifest.owned.size(),
               manifest.sequences.size(), staging.string());
  SegmentDatabaseSummary summary;
  if (!manifest.owned.empty()) {
    // The run over all its sequences (plates, prior), then this shard's sequences not done yet:
    // a sequence with a record in the staging catalog was finished by an earlier run of the shard.
    Database db = Database::Open(staging, /*read_only=*/false);
    shard_options.sequences = manifest.sequences;
    const SegmentRun run = PrepareSegmentRun(shard_options, &db);
    summary.plates = run.plates_source;
    std::set<int> done;
    for (const auto& [id, record] : db.Segmentations()) done.insert(id);
    std::vector<SequenceInfo> todo;
    int64_t total = 0;
    for (const SequenceInfo& s : run.sequences) {
      if (std::find(manifest.owned.begin(), manifest.owned.end(), s.name) == manifest.owned.end()) continue;
      if (done.count(s.id)) {
        ++summary.already_segmented;
        continue;
      }
      todo.push_back(s);
      total += s.num_frames;
    }
    ProgressOptions progress_options;
    progress_options.quiet = options.quiet;
    ProgressBar progress("segment", total, progress_options);
    for (const SequenceInfo& s : todo) summary.sequences.push_back(SegmentSequence(run, s, original, &db, &progress));
    progress.Finish();
  }
  FinishShard(staging);
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

}  // namespace vbc
