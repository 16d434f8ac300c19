// Queries: what a user asks vbc to produce — a motion performed by the actor, seen along a camera
// path, at a frame rate and an output size (DESIGN.md §2; issue 3 item 5).
//
// query.json:
//   {"format": "vbc-query", "version": 1,
//    "motion": {"file": "/abs/clip.bvh", "joint_map": "" | "/abs/map.json",
//               "frames": "0:120"   (frames of the motion after resampling to fps; "" = all)},
//    "fps": 45,                       (target frame rate; the motion is resampled to it)
//    "width": 640, "height": 480,     (output resolution)
//    "camera_path": { ...CameraPath JSON (camera/camera_path.h)... },
//    "camera": { ...a calibrated camera (CameraToJson) ... }   (optional: a real camera, e.g. one
//                held out of a database, seen from at every frame instead of the path; its size
//                is the query's and it has no lens distortion: targets are undistorted images),
//    "provenance": {"actor": "...", "camera_preset": "orbit", "created_by": "vbc query create"}}
// Target frame i is at time i / fps from the first selected motion frame. A camera path shorter
// than the motion holds its last pose (CameraPath::Evaluate clamps), and the summary says so.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/camera/camera_path.h"
#include "vbc/motion/motion.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct Query {
  std::filesystem::path motion_file;
  std::filesystem::path joint_map_file;  // empty = none
  std::string frames;                    // "a:b:step" of the resampled motion; empty = all
  double fps = 45;                       // > 0
  int width = 640;                       // > 0
  int height = 480;                      // > 0
  CameraPath camera_path = CameraPath::Fixed({});
  // A calibrated camera used for every frame instead of camera_path (see above).
  std::optional<Camera> camera;
  Json provenance = Json::object();

  // Throws InputError (naming `source`) on a non-positive size or fps, or a camera whose size is
  // not the query's or that has lens distortion.
  void Check(const std::string& source) const;
  Json ToJson() const;
  static Query FromJson(const Json& json, const std::string& source);
};

Query ReadQuery(const std::filesystem::path& path);
void WriteQuery(const std::filesystem::path& path, const Query& query);

// One target frame: the actor's pose and the camera that sees it.
struct QueryFrame {
  int index = 0;       // target frame number
  double time_s = 0;   // index / fps
  Pose pose;           // on the actor's skeleton
  Camera camera;
};

struct QueryEvaluation {
  std::vector<QueryFrame> frames;
  Motion motion;                  // the retargeted, resampled, selected motion
  bool camera_path_held = false;  // the motion outlasts the camera path (its end pose is held)
};

// Loads the motion, resamples it to the query's fps, retargets it onto the actor, selects the
// frames, and evaluates the camera path per frame. Relative paths resolve against `base_dir`.
QueryEvaluation EvaluateQuery(const Query& query, const Actor& actor,
                              const std::filesystem::path& base_dir = {});

enum class QueryCameraPreset { kOrbit, kFixed, kDolly };
std::string ToString(QueryCameraPreset preset);
QueryCameraPreset QueryCameraPresetFromString(const std::string& name);

struct QueryCreateOptions {
  double fps = 45;          // target frame rate, > 0
  int width = 640;          // output size, > 0
  int height = 480;
  std::string frames;       // "a:b:step" or empty
  std::filesystem::path joint_map_file;
  double vertical_fov_deg = 40;  // camera field of view, (1, 179)
  double camera_height_m = 1.4;  // eye height of the automatic presets
  double orbit_turns = 1.0;      // orbit: turns over the query's duration
  void Check() const;
};

// Writes a query whose camera is a preset placed automatically around the retargeted motion (the
// whole trajectory of the actor stays in frame), or a camera path file.
Query CreateQuery(const QueryCreateOptions& options, const Actor& actor,
                  const std::filesystem::path& motion_file, const std::string& preset_or_file);

}  // namespace vbc
