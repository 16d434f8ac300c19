#include "vbc/exe/commands_db.h"

#include <filesystem>
#include <iostream>

#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/database/image_store.h"
#include "vbc/database/shard.h"
#include "vbc/exe/command_helpers.h"
#include "vbc/pipeline/import_takes.h"
#include "vbc/pipeline/shard_merge.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

int DbInfoCommand(const DbInfoArgs& args) {
  const Database db = Database::Open(args.database, /*read_only=*/true);
  PrintJsonOrText(args.json, DatabaseInfoJson(db), DatabaseInfoText(db));
  return 0;
}

int DbVerifyCommand(const DbVerifyArgs& args) {
  VerifyOptions verify_options;
  verify_options.decode_images = !args.presence_only;
  const VerifyReport report = VerifyDatabase(args.database, verify_options);
  PrintSummary(args.json, report);
  return report.ok() ? 0 : 1;
}

int DbImportCommand(const DbImportArgs& args) {
  ImportOptions options = args.capture;
  options.store.format = ImageFormatFromName(args.image_format);
  const ImportTakesSummary summary = ImportTakes(options, args.keypoints, args.output);
  for (const ImportSummary& take : summary.imported)
    for (const std::string& note : take.notes) VBC_LOG_WARN("{}", note);
  std::cout << summary.ToJson().dump(2) << "\n";
  return 0;
}

int DbMergeCommand(const DbMergeArgs& args) {
  const MergeSummary summary = MergeDatabaseShards(args.merge, args.database);
  PrintSummary(args.json, summary);
  return 0;
}

int DbSegmentCommand(const DbSegmentArgs& args) {
  SegmentDatabaseOptions options = args.segment;
  options.prior = PriorModeFromName(args.prior);
  if (!args.shard.empty()) options.shard = ParseShardSpec(args.shard);
  const SegmentDatabaseSummary summary = SegmentDatabase(options, args.database);
  PrintSummary(args.json, summary);
  return 0;
}

int DbExportCommand(const DbExportArgs& args) {
  std::cout << ExportDatabase(args.export_options, args.database, args.output).ToJson().dump(2)
            << "\n";
  return 0;
}

int DbPosesCommand(const DbPosesArgs& args) {
  PoseExportOptions options = args.pose_export;
  options.which = PoseKindFromName(args.which);
  const PoseExportSummary summary = ExportDatabasePoses(options, args.database, args.output);
  VBC_LOG_INFO("wrote {}: {}", fs::path(args.output).string(), summary.ToText());
  return 0;
}

int DbOverlayCommand(const DbOverlayArgs& args) {
  OverlayOptions options = args.overlay;
  options.frames = args.frames;
  for (const fs::path& p : WriteTrackingOverlays(options, args.database, args.output))
    std::cout << p.string() << "\n";
  return 0;
}

int DbCheckTrackingCommand(const DbCheckTrackingArgs& args) {
  const TrackingCheck check = CheckTracking(args.check, args.database);
  PrintSummary(args.json, check);
  return 0;
}

int TrackCommand(const TrackArgs& args) {
  TrackDatabaseOptions options = args.track;
  if (!args.shard.empty()) options.shard = ParseShardSpec(args.shard);
  const TrackDatabaseSummary summary = TrackDatabase(options, args.database);
  Json j = summary.ToJson();
  std::string text = summary.ToText();
  if (args.errors) {
    const TrackingErrorSummary errors = TrackingErrors(args.database);
    j["errors"] = errors.ToJson();
    text += errors.ToText();
  }
  PrintJsonOrText(args.json, j, text);
  return 0;
}

}  // namespace vbc
