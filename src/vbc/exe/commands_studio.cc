#include "vbc/exe/commands_studio.h"

#include <filesystem>
#include <iostream>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/database/image_store.h"
#include "vbc/database/shard.h"
#include "vbc/exe/command_inputs.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

int QueryCreateCommand(const QueryCreateArgs& args) {
  const Actor actor = LoadActor(args.actor_file);
  int w = 0, h = 0;
  ParseImageSize(args.size, "--size", &w, &h);
  QueryCreateOptions options = args.query;
  options.width = w;
  options.height = h;
  options.joint_map_file = args.joint_map;
  const Query query = CreateQuery(options, actor, args.motion_file, args.camera_path);
  WriteQuery(args.output, query);
  const QueryEvaluation eval = EvaluateQuery(query, actor);
  VBC_LOG_INFO("wrote {}: {} frames at {:g} fps, {}x{}, camera {}{}", args.output,
               eval.frames.size(), query.fps, w, h, args.camera_path,
               eval.camera_path_held ? " (the path ends early: its last pose is held)" : "");
  return 0;
}

int StudioCaptureCommand(const StudioCaptureArgs& args) {
  const Actor actor = LoadActor(args.actor_file);
  CaptureOptions options = args.capture;
  options.motions = args.motions;
  options.in_place = !args.travel;
  if (!args.size.empty()) ParseImageSize(args.size, "--size", &options.width, &options.height);
  options.images.format = ImageFormatFromName(args.image_format);
  if (!args.shard.empty()) options.shard = ParseShardSpec(args.shard);
  const CaptureSummary summary = CaptureDatabase(options, actor, args.output);
  std::cout << "capture: " << summary.ToText() << "\n";
  const Database db = Database::Open(
      options.shard.sharded() ? ShardFolder(args.output, ShardKind::kCapture, options.shard)
                              : fs::path(args.output),
      /*read_only=*/true);
  std::cout << DatabaseInfoText(db);
  return 0;
}

int StudioRenderCommand(const StudioRenderArgs& args) {
  GroundTruthOptions options = args.ground_truth;
  options.write_video = !args.no_video;
  const Actor actor = LoadActor(args.actor_file);
  options.query_dir = fs::absolute(args.query_file).parent_path();
  const GroundTruthSummary summary =
      RenderGroundTruth(options, actor, ReadQuery(args.query_file), args.output);
  VBC_LOG_INFO(
      "wrote {} ground-truth frames ({}x{}) to {} ({:.1f} ms/frame){}", summary.frames,
      summary.width, summary.height, args.output, summary.ms_per_frame,
      summary.camera_path_held ? "; the camera path ends early and holds its last pose" : "");
  return 0;
}

}  // namespace vbc
