// `vbc actor build|import|info|fit`, `vbc motion info|retarget` and `vbc preview`: what each
// command does with its parsed options (main.cc declares the options; CLI11 stays there).
#pragma once

#include <string>

#include "vbc/actor/actor_import.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/pipeline/fit_actor.h"
#include "vbc/pipeline/preview.h"

namespace vbc {

struct ActorBuildArgs {
  bool sample = false;      // --sample: the sample actor instead of --mesh + --joints
  std::string mesh_file;    // --mesh
  std::string joints_file;  // --joints
  SampleActorOptions sample_options;
  std::string output;  // -o: the actor (.glb)
};
int ActorBuildCommand(const ActorBuildArgs& args);

struct ActorImportArgs {
  std::string file;  // the rigged asset
  ActorImportOptions import;
  std::string output;  // -o: the actor (.glb)
};
int ActorImportCommand(const ActorImportArgs& args);

struct ActorInfoArgs {
  std::string file;
  bool json = false;
};
int ActorInfoCommand(const ActorInfoArgs& args);

struct ActorFitArgs {
  FitActorOptions fit;   // actor, output, frames, ... of the fit
  std::string database;  // --db
  bool json = false;
};
int ActorFitCommand(const ActorFitArgs& args);

struct MotionInfoArgs {
  std::string file;
  bool json = false;
};
int MotionInfoCommand(const MotionInfoArgs& args);

struct MotionRetargetArgs {
  std::string actor_file, motion_file, joint_map;
  double fps = 0;      // --fps: resample first (0 = keep)
  std::string frames;  // --frames a:b:step of the result
  std::string output;  // -o: .bvh, or .json for the summary
  bool json = false;
};
int MotionRetargetCommand(const MotionRetargetArgs& args);

struct PreviewArgs {
  std::string actor_file, motion_file, joint_map;
  PreviewOptions preview;           // frames, skeleton, columns, cell width
  double fps = 0;                   // --fps: resample first (0 = keep)
  std::string view = "front";       // --view
  std::string shading = "texture";  // --shading
  std::string camera_file;          // --camera: a camera path JSON
  std::string output;               // -o: the image
};
int PreviewCommand(const PreviewArgs& args);

}  // namespace vbc
