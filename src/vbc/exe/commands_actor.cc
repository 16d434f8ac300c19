#include "vbc/exe/commands_actor.h"

#include <filesystem>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/actor_info.h"
#include "vbc/camera/camera_path.h"
#include "vbc/exe/command_helpers.h"
#include "vbc/exe/command_inputs.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/motion/motion_import.h"
#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/logging.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

int ActorBuildCommand(const ActorBuildArgs& args) {
  Timer timer;
  ActorBuildSummary summary;
  Actor actor;
  if (args.sample) {
    if (!args.mesh_file.empty() || !args.joints_file.empty())
      throw InputError("--sample builds the sample actor; drop --mesh/--joints");
    VBC_LOG_INFO("building the sample actor from {}", args.sample_options.mesh_file.string());
    actor = BuildSampleActor(args.sample_options, &summary);
  } else {
    if (args.mesh_file.empty() || args.joints_file.empty())
      throw InputError("actor build needs --sample, or both --mesh and --joints");
    ActorBuildOptions options = args.sample_options.build;
    actor = BuildActorFromMesh(options, args.mesh_file, args.joints_file, &summary);
  }
  SaveActorGlb(actor, args.output);
  VBC_LOG_INFO("bone heat: {}", summary.bone_heat.ToString());
  VBC_LOG_INFO("wrote {} ({} vertices, {} joints) in {:.1f} s", args.output,
               actor.mesh.num_vertices(), actor.skeleton.num_joints(), timer.ElapsedSeconds());
  return 0;
}

int ActorImportCommand(const ActorImportArgs& args) {
  const Actor actor = ImportRiggedActor(args.import, args.file);
  SaveActorGlb(actor, args.output);
  VBC_LOG_INFO("wrote {} ({} vertices, {} joints)", args.output, actor.mesh.num_vertices(),
               actor.skeleton.num_joints());
  return 0;
}

int ActorInfoCommand(const ActorInfoArgs& args) {
  const Actor actor = LoadActor(args.file);
  PrintJsonOrText(args.json, ActorInfoJson(actor), ActorInfoText(actor));
  return 0;
}

int ActorFitCommand(const ActorFitArgs& args) {
  const FitActorSummary summary = FitActorToDatabase(args.fit, args.database);
  PrintSummary(args.json, summary);
  return 0;
}

int MotionInfoCommand(const MotionInfoArgs& args) {
  const Motion motion = ImportMotion(MotionImportOptions{}, args.file);
  PrintJsonOrText(args.json, MotionInfoJson(motion), MotionInfoText(motion));
  return 0;
}

int MotionRetargetCommand(const MotionRetargetArgs& args) {
  const Actor actor = LoadActor(args.actor_file);
  RetargetSummary summary;
  const Motion motion =
      LoadMotionForActor(actor, args.motion_file, args.joint_map, args.fps, args.frames, &summary);
  if (fs::path(args.output).extension() == ".json") {
    WriteJsonFile(args.output, summary.ToJson());
  } else {
    WriteBvh(args.output, motion);
  }
  PrintSummary(args.json, summary);
  VBC_LOG_INFO("wrote {} ({} frames at {:g} fps)", args.output, motion.num_frames(), motion.fps);
  return 0;
}

int PreviewCommand(const PreviewArgs& args) {
  Timer timer;
  const Actor actor = LoadActor(args.actor_file);
  RetargetSummary retarget_summary;
  const Motion motion =
      LoadMotionForActor(actor, args.motion_file, args.joint_map, args.fps, "", &retarget_summary);
  PreviewOptions options = args.preview;
  options.view = PreviewViewFromString(args.view);
  options.shading = PreviewShadingFromString(args.shading);
  options.cell_height = static_cast<int>(1.4 * options.cell_width);
  if (!args.camera_file.empty()) options.camera_path = ReadCameraPath(args.camera_file);
  PreviewSummary summary;
  const cv::Mat sheet = RenderPreviewSheet(options, actor, motion, &summary);
  WriteImage(args.output, sheet);
  VBC_LOG_INFO("wrote {} ({} frames of {}; lowest vertex at {:.3f} m) in {:.1f} s", args.output,
               summary.cells, motion.num_frames(), summary.min_vertex_height_m,
               timer.ElapsedSeconds());
  return 0;
}

}  // namespace vbc
