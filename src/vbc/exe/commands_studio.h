// `vbc query create`, `vbc studio capture|render`: what each command does with its parsed options
// (main.cc declares the options; CLI11 stays there).
#pragma once

#include <string>
#include <vector>

#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/ground_truth.h"
#include "vbc/query/query.h"

namespace vbc {

struct QueryCreateArgs {
  std::string actor_file, motion_file, joint_map;
  QueryCreateOptions query;           // fps, frames, field of view
  std::string camera_path = "orbit";  // --camera-path: a preset or a camera path file
  std::string size = "640x480";       // --size WxH
  std::string output;                 // -o: query.json
};
int QueryCreateCommand(const QueryCreateArgs& args);

struct StudioCaptureArgs {
  std::string actor_file;
  CaptureOptions capture;            // rig, directions, frames, noise, ...
  std::vector<std::string> motions;  // --motion, repeatable
  std::string size;                  // --size WxH of a preset rig (empty: the preset's)
  bool travel = false;               // --travel: keep the motions' travel over the floor
  std::string image_format = "png";  // --format
  std::string shard;                 // --shard I/N
  std::string output;                // -o: the database folder
};
int StudioCaptureCommand(const StudioCaptureArgs& args);

struct StudioRenderArgs {
  std::string actor_file, query_file;
  GroundTruthOptions ground_truth;  // frames, noise, overwrite
  bool no_video = false;            // --no-video
  std::string output;               // -o: the ground-truth folder
};
int StudioRenderCommand(const StudioRenderArgs& args);

}  // namespace vbc
