// `vbc studio capture --shard I/N` (capture_plan.h, shard.h).
#include <fmt/format.h>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/shard.h"
#include "vbc/pipeline/capture_plan.h"
#include "vbc/util/logging.h"
#include "vbc/util/sha256.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Everything a capture's result depends on beyond the actor and the rig's calibration.
Json CaptureSettings(const CaptureOptions& options, const CapturePlan& plan) {
  Json settings = CaptureProvenance(options, plan.fps, plan.cameras);
  settings["motions"] = options.motions;
  settings["joint_map"] = options.joint_map_file.string();
  settings["image_format"] = ImageFormatName(options.images.format);
  settings["jpeg_quality"] = options.images.jpeg_quality;
  settings["png_compression"] = options.images.png_compression;
  return settings;
}

}  // namespace

CaptureSummary CaptureShard(const CaptureOptions& options, const Actor& actor, const CapturePlan& plan,
                            const fs::path& database_folder) {
  ShardManifest manifest;
  manifest.kind = ShardKind::kCapture;
  manifest.spec = options.shard;
  if (fs::exists(database_folder / kCatalogFileName))
    manifest.database = DatabaseFingerprint(Database::Open(database_folder, /*read_only=*/true));
  manifest.calibration = CalibrationDigest(plan.cameras);
  manifest.actor = Sha256Hex(ActorGlbBytes(actor));
  manifest.settings = CaptureSettings(options, plan);
  for (const PlannedSequence& s : plan.sequences) manifest.sequences.push_back(s.name);
  manifest.owned = OwnedSequences(manifest.sequences, options.shard);

  const fs::path staging = ShardFolder(database_folder, ShardKind::kCapture, options.shard);
  BeginShard(staging, manifest);
  CapturePlan mine = plan;
  mine.sequences.clear();
  for (size_t i = 0; i < plan.sequences.size(); ++i)
    if (options.shard.Owns(static_cast<int>(i))) mine.sequences.push_back(plan.sequences[i]);
  VBC_LOG_INFO("shard {}: {} of {} sequences into {}", options.shard.ToString(), mine.sequences.size(),
               plan.sequences.size(), staging.string());
  const CaptureSummary summary = FilmCapture(options, actor, mine, staging);
  FinishShard(staging);
  return summary;
}

}  // namespace vbc
