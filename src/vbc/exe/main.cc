// The `vbc` command line. Only argument parsing lives here; every command calls the library.
// (CLI11 is included in this translation unit only: it costs seconds of compile time per file.)
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <opencv2/imgcodecs.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/actor_import.h"
#include "vbc/actor/actor_info.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/camera/camera_path.h"
#include "vbc/exe/command_helpers.h"
#include "vbc/exe/command_inputs.h"
#include "vbc/exe/slurm_command.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/motion/joint_map.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/resample.h"
#include "vbc/motion/retarget.h"
#include "vbc/database/capture_import.h"
#include "vbc/database/db_export.h"
#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/demo/compare_video.h"
#include "vbc/demo/demo.h"
#include "vbc/demo/holdout.h"
#include "vbc/eval/evaluate.h"
#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/ground_truth.h"
#include "vbc/pipeline/pose_export.h"
#include "vbc/pipeline/preview.h"
#include "vbc/pipeline/fit_actor.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/pipeline/tracking_check.h"
#include "vbc/pipeline/segment_database.h"
#include "vbc/pipeline/shard_merge.h"
#include "vbc/pipeline/import_takes.h"
#include "vbc/pipeline/tracking_overlay.h"
#include "vbc/query/query.h"
#include "vbc/report/report.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/plan_view.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth_command.h"
#include "vbc/synthesis/synth_options_json.h"
#include "vbc/synthesis/synth_shards.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/limits.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace fs = std::filesystem;
using namespace vbc;

int main(int argc, char** argv) {
  CLI::App app{"vbc: video-based characters. Photo-realistic video of a captured actor performing new "
               "motions from new viewpoints, assembled from a multi-view video database (Xu et al. 2011)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vbc 0.1.0");
  std::string log_level = "info";
  int threads = 0;
  app.add_option("--log-level", log_level, "Logging: trace, debug, info, warn, error, off")->capture_default_str();
  app.add_option("--threads", threads, "Worker threads (0 = all cores)")->capture_default_str();

  // ---- vbc actor ...
  CLI::App* actor_cmd = app.add_subcommand("actor", "Build, import and inspect actors (.glb)");
  actor_cmd->require_subcommand(1);

  CLI::App* build = actor_cmd->add_subcommand(
      "build", "Build an actor from an unrigged mesh plus a joints file (bone-heat weights), or the sample actor");
  bool sample = false;
  std::string mesh_file, joints_file, out_file;
  SampleActorOptions sample_options;
  build->add_flag("--sample", sample,
                  "The sample actor: Debian's MakeHuman mesh (assimp-testmodels) with vbc's joints, bone-heat "
                  "weights and a painted outfit");
  build->add_option("--mesh", mesh_file, "Mesh file Assimp reads (OBJ, glTF, FBX, Collada, ...)")->check(CLI::ExistingFile);
  build->add_option("--joints", joints_file, "Joints file (JSON; see data/sample_actor/joints.json)")->check(CLI::ExistingFile);
  build->add_option("--texture-size", sample_options.outfit.texture_size, "Sample outfit texture size, pixels")->capture_default_str();
  build->add_option("--seed", sample_options.outfit.seed, "Sample outfit random seed")->capture_default_str();
  build->add_option("--heat", sample_options.build.bone_heat.heat_constant, "Bone-heat constant c (Baran & Popovic: 1)")->capture_default_str();
  build->add_option("-o,--output", out_file, "Output actor (.glb)")->required();

  CLI::App* import = actor_cmd->add_subcommand("import", "Import a rigged actor (glTF/GLB, FBX, Collada) into vbc's .glb");
  std::string import_file;
  ActorImportOptions import_options;
  import->add_option("file", import_file, "Rigged, textured asset")->required()->check(CLI::ExistingFile);
  import->add_option("--unit-scale", import_options.unit_scale, "Scale to metres (0.01 for centimetre FBX)")->capture_default_str();
  import->add_option("-o,--output", out_file, "Output actor (.glb)")->required();

  CLI::App* info = actor_cmd->add_subcommand("info", "Summarize an actor (vbc .glb or any rigged asset)");
  std::string info_file;
  bool json = false;
  info->add_option("file", info_file, "Actor file")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", json, "Print a stable JSON object instead of text");

  CLI::App* fit = actor_cmd->add_subcommand(
      "fit", "Fit a template actor's bone lengths and girths to the person a multi-view database shows (its masks, and keypoints when given); writes an actor vbc track can use");
  FitActorOptions fit_options;
  std::string fit_db;
  fit->add_option("--db", fit_db, "Database folder (masks and calibration)")->required()->check(CLI::ExistingDirectory);
  fit->add_option("--actor", fit_options.actor_file, "Template actor (.glb or rigged asset): the sample actor, or any imported one")->required()->check(CLI::ExistingFile);
  fit->add_option("-o,--output", fit_options.output, "Fitted actor (.glb)")->required();
  fit->add_option("--frames", fit_options.frames, "Time steps to fit to, spread over the sequences")->capture_default_str();
  fit->add_option("--sequences", fit_options.sequences, "Sequences the time steps come from (default all)");
  fit->add_option("--keypoints", fit_options.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera (limb lengths start from their triangulation)")->check(CLI::ExistingDirectory);
  fit->add_option("--keypoint-model", fit_options.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  fit->add_option("--rounds", fit_options.fit.rounds, "Pose and shape steps alternated")->capture_default_str();
  fit->add_option("--image-scale", fit_options.fit.tracker.image_scale, "Fit on images, masks and keypoints scaled by this, [0, 1]; 0 = auto (the largest side at most 1024 px)")->capture_default_str();
  fit->add_flag("--json", json, "Print the summary as JSON");

  // ---- vbc motion ...
  CLI::App* motion_cmd = app.add_subcommand("motion", "Inspect and retarget motion files (BVH, FBX, glTF)");
  motion_cmd->require_subcommand(1);
  CLI::App* motion_info = motion_cmd->add_subcommand("info", "Summarize a motion file");
  std::string motion_file;
  motion_info->add_option("file", motion_file, "Motion file")->required()->check(CLI::ExistingFile);
  motion_info->add_flag("--json", json, "Print a stable JSON object instead of text");

  CLI::App* retarget = motion_cmd->add_subcommand("retarget", "Retarget a motion onto an actor; writes BVH on the actor's skeleton");
  std::string actor_file, joint_map, frames;
  double fps = 0;
  retarget->add_option("--actor", actor_file, "Actor (.glb)")->required()->check(CLI::ExistingFile);
  retarget->add_option("--motion", motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  retarget->add_option("--joint-map", joint_map, "JSON {source joint: hub joint or \"\"} for names no table knows")->check(CLI::ExistingFile);
  retarget->add_option("--fps", fps, "Resample to this frame rate first (0 = keep)")->capture_default_str();
  retarget->add_option("--frames", frames, "Frame range a:b:step of the result");
  retarget->add_option("-o,--output", out_file, "Output .bvh (or .json: retarget summary)")->required();
  retarget->add_flag("--json", json, "Print the retarget summary as JSON");

  // ---- vbc preview
  CLI::App* preview = app.add_subcommand("preview", "Contact sheet of an actor performing a motion");
  PreviewOptions preview_options;
  std::string view = "front", shading = "texture", camera_file;
  preview->add_option("--actor", actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  preview->add_option("--motion", motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  preview->add_option("--joint-map", joint_map, "JSON joint map for unknown source joint names")->check(CLI::ExistingFile);
  preview->add_option("--frames", preview_options.frames, "Frames a:b:step of the motion (default: 12 spread over the clip)");
  preview->add_option("--fps", fps, "Resample the motion first (0 = keep)")->capture_default_str();
  preview->add_option("--view", view, "Tracking view: front, back, left, right, three-quarter")->capture_default_str();
  preview->add_option("--camera", camera_file, "Camera path JSON (vbc camera path) instead of the tracking view")->check(CLI::ExistingFile);
  preview->add_option("--shading", shading, "texture, parts (body-part colours) or weights (dominant joint)")->capture_default_str();
  preview->add_flag("--skeleton", preview_options.draw_skeleton, "Draw the bones on top");
  preview->add_option("--columns", preview_options.columns, "Cells per row")->capture_default_str();
  preview->add_option("--cell", preview_options.cell_width, "Cell width in pixels (height = 1.4 x width)")->capture_default_str();
  preview->add_option("-o,--output", out_file, "Output image (.png/.jpg)")->required();

  // ---- vbc query ...
  CLI::App* query_cmd = app.add_subcommand("query", "Queries: what to synthesize (motion, camera path, fps, size, frames)");
  query_cmd->require_subcommand(1);
  CLI::App* query_create = query_cmd->add_subcommand("create", "Write a query.json; presets are placed around the actor's motion so it stays in frame");
  QueryCreateOptions query_options;
  std::string camera_path_spec = "orbit", size = "640x480";
  query_create->add_option("--actor", actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  query_create->add_option("--motion", motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  query_create->add_option("--joint-map", joint_map, "JSON joint map for unknown source joint names")->check(CLI::ExistingFile);
  query_create->add_option("--camera-path", camera_path_spec, "Preset (orbit, fixed, dolly) or a camera path JSON file")->capture_default_str();
  query_create->add_option("--fps", query_options.fps, "Target frame rate (the motion is resampled)")->capture_default_str();
  query_create->add_option("--size", size, "Output size WxH")->capture_default_str();
  query_create->add_option("--frames", query_options.frames, "Frames a:b:step of the resampled motion (default: all)");
  query_create->add_option("--fov", query_options.vertical_fov_deg, "Vertical field of view of the presets, degrees")->capture_default_str();
  query_create->add_option("-o,--output", out_file, "Output query (.json)")->required();

  // ---- vbc studio ...
  CLI::App* studio_cmd = app.add_subcommand("studio", "The virtual studio: film an actor into a database, render ground truth");
  studio_cmd->require_subcommand(1);
  CLI::App* capture = studio_cmd->add_subcommand(
      "capture", "Film the actor with a rig into a multi-view database (resumable: rerun to finish)");
  CaptureOptions capture_options;
  std::string image_format = "png";
  std::vector<std::string> capture_motions;
  capture->add_option("--actor", actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  capture->add_option("--rig", capture_options.rig, "Rig preset (small8, paper12) or a calibration file/folder")->capture_default_str();
  std::string builtin_names;
  for (const std::string& n : BasicMotionNames()) builtin_names += (builtin_names.empty() ? "" : ", ") + n;
  capture->add_option("--motion", capture_motions, "builtin:all, builtin:<name> (" + builtin_names + ") or motion files (BVH, FBX, glTF); repeatable")->required();
  capture->add_option("--joint-map", capture_options.joint_map_file, "JSON joint map for motion files")->check(CLI::ExistingFile);
  capture->add_option("--directions", capture_options.directions, "Perform each motion facing N directions (0, 360/N, ...)")->capture_default_str();
  capture->add_option("--frames", capture_options.frames, "Frames per sequence: N (the first N) or a:b:step; default all");
  capture->add_option("--fps", capture_options.fps, "Capture frame rate (0 = the rig's)")->capture_default_str();
  std::string capture_size;
  capture->add_option("--size", capture_size, "Image size WxH of a preset rig's cameras, same field of view (default: the preset's, paper12 1296x972, small8 640x480)");
  bool travel = false;
  capture->add_flag("--travel", travel, "Keep the motions' travel over the floor (default: in place, like a treadmill)");
  capture->add_option("--tracking-noise", capture_options.noise.mean_joint_error_m, "Mean joint error of the stored (tracked) poses, metres")->capture_default_str();
  capture->add_option("--noise-seed", capture_options.noise.seed, "Seed of the tracking errors")->capture_default_str();
  capture->add_option("--seed", capture_options.studio.seed, "Seed of the studio (sensor noise, colour responses)")->capture_default_str();
  capture->add_option("--format", image_format, "Image storage: png, jpeg or mp4 (masks are always PNG)")->capture_default_str();
  capture->add_flag("--untracked", capture_options.untracked, "Store no tracked poses: images, masks and calibration as a real studio gives them (track with vbc track); true poses are kept for measuring");
  std::string capture_shard;
  capture->add_option("--shard", capture_shard, "I/N (0-based): film only sequences I, I+N, ... into DB/shards/capture-I-of-N; vbc db merge DB folds the N shards in (docs/cluster.md)");
  capture->add_option("-o,--output", out_file, "Database folder (created, or resumed when it exists)")->required();

  CLI::App* render = studio_cmd->add_subcommand("render", "Ground truth for a query: RGBA frames, masks, mp4");
  GroundTruthOptions gt_options;
  std::string query_file;
  render->add_option("--actor", actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  render->add_option("--query", query_file, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  render->add_option("--frames", gt_options.frames, "Target frames a:b:step (default all)");
  render->add_flag("--noise", gt_options.sensor_noise, "Add the studio's sensor noise to the truth");
  bool no_video = false;
  render->add_flag("--no-video", no_video, "Skip video.mp4");
  render->add_flag("--overwrite", gt_options.overwrite, "Replace an earlier ground truth in the output folder (else it is refused): its frames, masks, plates, video and summary are removed first");
  render->add_option("-o,--output", out_file, "Output folder")->required();

  // ---- vbc db ...
  CLI::App* db_cmd = app.add_subcommand("db", "Inspect and check multi-view databases");
  db_cmd->require_subcommand(1);
  std::string db_dir;
  CLI::App* db_info = db_cmd->add_subcommand("info", "Summarize a database");
  db_info->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_info->add_flag("--json", json, "Print a stable JSON object instead of text");
  CLI::App* db_verify = db_cmd->add_subcommand("verify", "Check every file and count; exits 1 on any problem");
  bool presence_only = false;
  db_verify->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_verify->add_flag("--presence-only", presence_only, "Check that files exist without decoding them");
  db_verify->add_flag("--json", json, "Print the report as JSON");

  CLI::App* db_import = db_cmd->add_subcommand(
      "import", "Import a real capture (calibration + an image folder or a video per camera) as an untracked database");
  ImportOptions import_capture;
  std::string import_format = "png";
  db_import->add_option("--calibration", import_capture.calibration, "cameras.json, EasyMocap folder/intri.yml, or Qualisys .qca.txt")->required()->check(CLI::ExistingPath);
  db_import->add_option("--images", import_capture.images, "Folder with one image folder or video (<camera>.mp4) per camera, or one such folder per take (each imported as the sequence of its name)")->required()->check(CLI::ExistingDirectory);
  db_import->add_option("--masks", import_capture.masks, "Folder with one mask folder or video per camera (default: all 255 until vbc db segment)")->check(CLI::ExistingDirectory);
  db_import->add_option("--background", import_capture.background, "Clean plates: <camera>.png per camera, or a folder <camera>/ of plates")->check(CLI::ExistingDirectory);
  std::string import_keypoints;
  db_import->add_option("--keypoints", import_keypoints, "OpenPose-style 2D keypoint JSON, one folder per camera: checked against the frames and kept in the database (vbc actor fit and vbc track use them)")->check(CLI::ExistingDirectory);
  db_import->add_option("--sequence", import_capture.sequence, "Sequence name (one take; a folder of takes names them by their subfolders)")->capture_default_str();
  db_import->add_option("--first-frame", import_capture.first_frame, "First frame to import")->capture_default_str();
  db_import->add_option("--num-frames", import_capture.num_frames, "Frames to import (-1 = all)")->capture_default_str();
  db_import->add_option("--fps", import_capture.fps, "Frame rate (0 = the videos', 25 for image folders)")->capture_default_str();
  db_import->add_option("--size-tolerance", import_capture.size_tolerance_px, "Accept sources up to N px smaller than the calibration (cropped)")->capture_default_str();
  db_import->add_option("--format", import_format, "Image storage: png, jpeg or mp4")->capture_default_str();
  db_import->add_option("--world-up", import_capture.world_up, "The calibration's up axis (+x ... -z), turned onto vbc's +Y; auto = the cameras' image-up, keep = no change")->capture_default_str();
  db_import->add_option("-o,--output", out_file, "Database folder to create, or to add the sequence to (same calibration)")->required();
  CLI::App* db_merge = db_cmd->add_subcommand("merge", "Fold the N shards of a sharded capture, track or segment (--shard I/N: DB/shards/<kind>-I-of-N) into the catalog in one transaction, then remove them; refuses missing, incomplete or foreign shards");
  MergeOptions merge_options;
  db_merge->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_merge->add_flag("--keep-shards", merge_options.keep_shards, "Leave the shard folders in place after the merge");
  db_merge->add_flag("--json", json, "Print the summary as JSON");
  CLI::App* db_segment = db_cmd->add_subcommand(
      "segment", "Foreground masks from background plates (given, stored, or a temporal median that leaves out the people of the keypoints the database keeps), refined by the tracked mesh when the database is tracked, else by the actor's keypoints; replaces the masks");
  SegmentDatabaseOptions segment_options;
  std::string segment_prior = "auto";
  db_segment->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_segment->add_option("--background", segment_options.background, "Clean plates: <camera>.png per camera, or a folder <camera>/ of plate images (stored into the database)")->check(CLI::ExistingDirectory);
  db_segment->add_option("--sequences", segment_options.sequences, "Sequences to segment (default all)");
  db_segment->add_option("--prior", segment_prior, "Shape prior: auto (the tracked mesh when tracked, else the kept keypoints' actor region), on (the tracked mesh, required), off (none)")->capture_default_str();
  db_segment->add_option("--actor", segment_options.actor_file, "Actor of the tracked poses (default: DB/actor.glb)")->check(CLI::ExistingFile);
  db_segment->add_option("--median-frames", segment_options.median_frames, "Frames per camera in the temporal median plate (without plates)")->capture_default_str();
  db_segment->add_option("--threshold", segment_options.segmentation.subtraction.threshold_sigmas, "Foreground when this many noise sigmas from the plate")->capture_default_str();
  db_segment->add_flag("!--no-shadows", segment_options.segmentation.subtraction.suppress_shadows, "Do not recognize cast shadows (every change is foreground)");
  std::string segment_shard;
  db_segment->add_option("--shard", segment_shard, "I/N (0-based): segment only sequences I, I+N, ... (of --sequences, else all) into DB/shards/segment-I-of-N, plates and prior decided over all of them; vbc db merge DB folds the N shards in (docs/cluster.md)");
  db_segment->add_flag("--json", json, "Print the summary as JSON");
  CLI::App* db_export = db_cmd->add_subcommand(
      "export", "Write a database out as plain files: EasyMocap calibration, images and masks per sequence and camera, plates, and the vbc db import commands that read it back");
  ExportOptions export_options;
  db_export->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_export->add_option("--sequences", export_options.sequences, "Sequences to export (default all)");
  db_export->add_option("-o,--output", out_file, "Output folder (must not exist yet)")->required();
  CLI::App* db_poses = db_cmd->add_subcommand("poses", "Export a database's stored poses: canonical joints as JSON, or one sequence as BVH");
  PoseExportOptions pose_export;
  std::string pose_which = "tracked";
  db_poses->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_poses->add_option("--which", pose_which, "Which poses: tracked or true")->capture_default_str();
  db_poses->add_option("--sequence", pose_export.sequence, "Sequence name (default: all for .json; required for .bvh when there are several)");
  db_poses->add_option("--actor", pose_export.actor, "Actor whose skeleton the BVH uses (default: DB/actor.glb)")->check(CLI::ExistingFile);
  db_poses->add_option("-o,--output", out_file, "Output file: .json (canonical joints) or .bvh (full poses)")->required();
  CLI::App* db_overlay = db_cmd->add_subcommand("overlay", "Draw the tracked mesh over a database's images (all cameras of a frame in a row), to check a tracking by eye");
  OverlayOptions overlay_options;
  std::string overlay_frames;
  db_overlay->add_option("database", db_dir, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_overlay->add_option("--sequence", overlay_options.sequence, "Sequence name (default: the first)");
  db_overlay->add_option("--frames", overlay_frames, "Frames a:b:step (default: 4 spread over the sequence)");
  db_overlay->add_option("--tile-height", overlay_options.tile_height, "Height of each camera's tile, pixels")->capture_default_str();
  db_overlay->add_flag("--true", overlay_options.true_pose, "Draw the true pose (virtual studio) instead of the tracked one");
  db_overlay->add_flag("--full-frame", overlay_options.full_frame, "Whole images (default: each tile zoomed onto the mesh)");
  db_overlay->add_option("-o,--output", out_file, "Output folder (one PNG per frame)")->required();
  CLI::App* db_check = db_cmd->add_subcommand("check-tracking", "Check a tracking against other tools' measurements of the same footage: tracked joints reprojected onto 2D keypoints (px, per camera) and their distance to 3D markers (cm)");
  TrackingCheckOptions check_options;
  db_check->add_option("database", db_dir, "Database folder (tracked)")->required()->check(CLI::ExistingDirectory);
  db_check->add_option("--sequence", check_options.sequence, "Sequence name (default: the only one)");
  db_check->add_option("--keypoints", check_options.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera")->check(CLI::ExistingDirectory);
  db_check->add_option("--keypoint-model", check_options.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  db_check->add_option("--min-confidence", check_options.min_keypoint_confidence, "Keypoints below this confidence are not counted")->capture_default_str();
  db_check->add_option("--markers", check_options.markers_file, "3D markers: OpenSim/Pose2Sim .trc, an EasyMocap keypoints3d/ folder, or vbc poses .json (vbc db poses)")->check(CLI::ExistingPath);
  db_check->add_option("--markers-up", check_options.markers_up, "Up axis of the TRC relative to the calibration: auto, y, z")->capture_default_str();
  db_check->add_flag("--json", json, "Print a JSON object instead of text");

  // ---- vbc track
  CLI::App* track_cmd = app.add_subcommand(
      "track", "Performance capture (paper §4): fit the actor's pose to every time step's masks, images (and keypoints, markers); writes the tracked poses into the database (resumable per sequence)");
  TrackDatabaseOptions track_options;
  std::string track_db;
  bool track_errors = false;
  track_cmd->add_option("--db", track_db, "Database folder")->required()->check(CLI::ExistingDirectory);
  track_cmd->add_option("--actor", track_options.actor_file, "Actor to track with (.glb; e.g. from vbc actor fit); default the database's actor.glb")->check(CLI::ExistingFile);
  track_cmd->add_option("--sequences", track_options.sequences, "Sequences to track (default all not tracked yet)");
  track_cmd->add_option("--keypoints", track_options.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera")->check(CLI::ExistingDirectory);
  track_cmd->add_option("--keypoint-model", track_options.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  track_cmd->add_option("--markers", track_options.markers_file, "3D markers: OpenSim/Pose2Sim .trc, an EasyMocap keypoints3d/ folder, or vbc poses .json (vbc db poses)")->check(CLI::ExistingPath);
  track_cmd->add_option("--markers-up", track_options.markers_up, "Up axis of the TRC relative to the calibration: auto, y, z")->capture_default_str();
  track_cmd->add_flag("--markers-only", track_options.markers_only, "From the markers alone (masks, images, keypoints unread): another tool's poses fitted onto the actor as the database's tracked poses");
  track_cmd->add_flag("--replace", track_options.replace, "Replace the tracked poses the database already has (with --sequences: of those sequences only)");
  track_cmd->add_option("--outer-iterations", track_options.tracker.outer_iterations, "Correspondence updates per time step")->capture_default_str();
  track_cmd->add_option("--flow-points", track_options.tracker.flow_points_per_camera, "Surface points followed by optical flow per camera (0 = no appearance term)")->capture_default_str();
  track_cmd->add_option("--image-scale", track_options.tracker.image_scale, "Track on images, masks and keypoints scaled by this, [0, 1]; 0 = auto (the largest side at most 1024 px)")->capture_default_str();
  track_cmd->add_option("--recover-iou", track_options.tracker.recover_iou, "Re-initialize a time step whose mean silhouette IoU falls below this")->capture_default_str();
  std::string track_shard;
  track_cmd->add_option("--shard", track_shard, "I/N (0-based): track only sequences I, I+N, ... into DB/shards/track-I-of-N; vbc db merge DB folds the N shards in (docs/cluster.md)");
  track_cmd->add_flag("--errors", track_errors, "Afterwards, print the joint error against the database's true poses (virtual studio)");
  track_cmd->add_flag("--json", json, "Print the summary as JSON");

  // ---- vbc retrieve
  CLI::App* retrieve_cmd = app.add_subcommand(
      "retrieve", "Find the database frames to synthesize every target frame from (paper §5) -> plan.json");
  RetrieveCommandOptions retrieve_options;
  RetrievalOptions& ro = retrieve_options.retrieval;
  retrieve_cmd->add_option("--db", retrieve_options.database, "Database folder (vbc studio capture)")->required()->check(CLI::ExistingDirectory);
  retrieve_cmd->add_option("--query", retrieve_options.query, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  retrieve_cmd->add_option("--actor", retrieve_options.actor, "Actor the database was captured with (default: DB/actor.glb)")->check(CLI::ExistingFile);
  bool no_blend_holds = false;
  // The retrieval options, shared by `retrieve` and `run`.
  auto add_retrieval_options = [&](CLI::App* c) {
    c->add_option("--candidates", ro.num_candidates, "Candidates per target frame, K")->capture_default_str();
    c->add_option("--lambda", ro.lambda, "Weight of the camera distance in D")->capture_default_str();
    c->add_option("--min-length", ro.min_sequence_length, "Shortest sequence-to-sequence match, l")->capture_default_str();
    c->add_option("--alpha-rank", ro.alpha_rank, "Weight of the mean rank in the sequence score")->capture_default_str();
    c->add_option("--theta-vis", ro.theta_vis_factor, "Factor of the frame-to-sequence visibility threshold")->capture_default_str();
    c->add_option("--transition-window", ro.transition_window, "Frames blended where two sequences meet")->capture_default_str();
    c->add_option("--facing-weight", ro.facing_weight, "Weight of the world-facing difference in D (lighting; 0 = the paper's D)")->capture_default_str();
    c->add_option("--head-match", ro.head_match_factor, "Head from the body's match where its face visibility is at least this share of the best head source's (0 = always §5.4's source)")->capture_default_str();
    c->add_option("--alternate-gap", ro.alternate_min_gap, "Frames an alternate keeps from the match and the other alternates of the same database sequence")->capture_default_str();
    c->add_option("--alternates", ro.alternates, "Per target frame, the best candidates of this many other database frames, for full-mode synthesis to average with the match")->capture_default_str();
    c->add_flag("--no-blend-holds", no_blend_holds, "Blend only where sequences meet (the paper), not at frame-to-sequence holds");
  };
  add_retrieval_options(retrieve_cmd);
  retrieve_cmd->add_option("--timeline", retrieve_options.timeline, "Also draw the timeline (.png/.jpg)");
  retrieve_cmd->add_option("-o,--output", retrieve_options.output, "Output plan (.json)")->required();

  // ---- vbc plan ...
  CLI::App* plan_cmd = app.add_subcommand("plan", "Inspect retrieval plans");
  plan_cmd->require_subcommand(1);
  CLI::App* plan_show = plan_cmd->add_subcommand("show", "Print a plan readably; -o draws its timeline (paper Fig. 3)");
  std::string plan_file;
  bool per_frame = false;
  plan_show->add_option("plan", plan_file, "plan.json (vbc retrieve)")->required()->check(CLI::ExistingFile);
  plan_show->add_flag("--frames", per_frame, "Also one line per target frame");
  plan_show->add_flag("--json", json, "Print the plan's summary as JSON");
  plan_show->add_option("-o,--output", out_file, "Timeline picture (.png/.jpg)");

  // ---- vbc synth / vbc run
  CLI::App* synth_cmd = app.add_subcommand("synth", "Synthesize the target video from a plan (paper §6): RGBA frames, video.mp4, summary.json");
  CLI::App* run_cmd = app.add_subcommand("run", "retrieve + synth in one go: OUT/plan.json, OUT/plan.png and the video");
  SynthCommandOptions synth_options;
  std::string synth_mode = "full", synth_options_file;
  bool no_color_adjust = false, no_temporal_blend = false, no_color_match = false, no_head = false, no_relight = false,
       no_part_lighting = false, transition_flow = false, debug_layers = false;
  for (CLI::App* c : {synth_cmd, run_cmd}) {
    c->add_option("--mode", synth_mode, "full, static or best-frame")->capture_default_str();
    c->add_option("--frames", synth_options.frames, "Target frames a:b:step (default all); any range gives the same pixels");
    c->add_option("--background", synth_options.background, "Background plate: image, folder of frame_XXXXXX.png (e.g. GT/backdrop), or #rrggbb (default: the colour of the database's plates, else of its images outside the masks)");
    c->add_option("--options", synth_options_file, "Tuning options, JSON shaped like summary.json's \"options\" (whole or in part; a summary.json itself gives a result's options back); docs/formats.md lists them")->check(CLI::ExistingFile);
    c->add_flag("--no-color-adjust", no_color_adjust, "Do not colour-adjust filling cameras");
    c->add_flag("--no-temporal-blend", no_temporal_blend, "Do not blend transition windows");
    c->add_flag("--transition-flow", transition_flow, "Align a transition window's partner to the frame with optical flow before blending (the paper; default: blend the two mesh-guided warps as they are)");
    c->add_flag("--no-color-match", no_color_match, "Do not colour-match new sequences to the previous frame");
    c->add_flag("--no-head", no_head, "Warp the head with the body instead of from its own source");
    c->add_flag("--no-relight", no_relight, "Copy source colours as lit in the source's pose (no relighting by the database's fitted studio lighting)");
    c->add_flag("--no-part-lighting", no_part_lighting, "Fit one studio lighting for the whole body (default: per body part, drawn toward the whole body's)");
    c->add_flag("--debug", debug_layers, "Also write debug/ layers (sources, holes, ignored source pixels)");
    c->add_flag("--no-video", no_video, "Skip video.mp4");
    c->add_flag("--cache-lighting", synth_options.cache_lighting, "Cache the fitted studio lighting in the database (DB/lighting.json, for every plan of it; default: beside the plan, the database is only read)");
    c->add_flag("--overwrite", synth_options.overwrite, "Replace an earlier synth result in the output folder (else it is refused): its frames, video.mp4, summary.json and debug/ are removed first");
  }
  synth_cmd->add_option("--plan", synth_options.plan, "plan.json (vbc retrieve) (required, but with --assemble)")->check(CLI::ExistingFile);
  std::string synth_shard;
  bool synth_assemble = false;
  synth_cmd->add_option("--shard", synth_shard, "I/N (0-based): only the I-th of N contiguous blocks of the frames, into OUT/shards/frames-I-of-N (same pixels); then vbc synth --assemble -o OUT");
  synth_cmd->add_flag("--assemble", synth_assemble, "Assemble OUT from its N frame ranges (OUT/shards/frames-I-of-N, all complete): frames, video.mp4 and summary.json as one run writes them");
  synth_cmd->add_option("--db", synth_options.database, "Database folder (default: the plan's)")->check(CLI::ExistingDirectory);
  synth_cmd->add_option("--actor", synth_options.actor, "Actor (default: DB/actor.glb)")->check(CLI::ExistingFile);
  synth_cmd->add_option("-o,--output", synth_options.output, "Output folder")->required();
  std::string run_db, run_query, run_actor;
  run_cmd->add_option("--db", run_db, "Database folder (vbc studio capture)")->required()->check(CLI::ExistingDirectory);
  run_cmd->add_option("--query", run_query, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("--actor", run_actor, "Actor the database was captured with (default: DB/actor.glb)")->check(CLI::ExistingFile);
  add_retrieval_options(run_cmd);
  run_cmd->add_option("-o,--output", synth_options.output, "Output folder")->required();

  // ---- vbc eval
  CLI::App* eval_cmd = app.add_subcommand(
      "eval", "Compare results with ground truth: PSNR, SSIM, detail ratio, FLIP, head PSNR/SSIM/detail, tOF, tDE");
  std::vector<std::string> result_specs;
  std::string truth_dir;
  EvalOptions eval_options;
  eval_cmd->require_subcommand(0, 1);
  eval_cmd->add_option("--result", result_specs, "name=FOLDER (or FOLDER); repeat to compare modes (required)");
  eval_cmd->add_option("--truth", truth_dir, "Ground-truth folder (vbc studio render) (required)")->check(CLI::ExistingDirectory);
  eval_cmd->add_option("--dilation", eval_options.metrics.region_dilation_px, "Actor region: union of masks dilated by this many pixels")->capture_default_str();
  eval_cmd->add_option("--psnr-cap", eval_options.metrics.psnr_cap_db, "PSNR reported for identical frames, dB")->capture_default_str();
  eval_cmd->add_option("--zone-rim", eval_options.metrics.zone_rim_px,
                       "tDE by zone: the rim is this many pixels inside the truth mask's edge (summary.json tde_zones)")
      ->capture_default_str();
  eval_cmd->add_option("--flip-ppd", eval_options.flip.pixels_per_degree,
                       "FLIP: pixels per degree of the viewer (67 = the paper's 0.7 m wide 3840-pixel monitor at 0.7 m)")
      ->capture_default_str();
  eval_cmd->add_option("-o,--output", out_file, "Output folder: per-frame CSV, summary.json, metrics.png (required)");
  CLI::App* holdout_cmd = eval_cmd->add_subcommand(
      "holdout", "Judge vbc on a camera it never saw: the database's own tracked poses synthesized from camera C's calibration without C's images (full, static, best-frame), compared with C's images");
  HoldoutOptions holdout_options;
  holdout_cmd->add_option("--db", holdout_options.database, "Database folder (tracked)")->required()->check(CLI::ExistingDirectory);
  holdout_cmd->add_option("--camera", holdout_options.camera, "The held-out camera's name")->required();
  holdout_cmd->add_option("--sequence", holdout_options.sequence, "The query's sequence (default: the first)");
  holdout_cmd->add_option("--frames", holdout_options.frames, "Query frames a:b of the sequence (default: the held-out frames, else all)");
  holdout_cmd->add_option("--holdout-frames", holdout_options.holdout_frames, "Time steps a:b removed from the database for every camera (novel pose)");
  holdout_cmd->add_option("-o,--output", holdout_options.output, "Output folder: source_db/, truth/, plan.json, full/ static/ best-frame/, eval/, report.html, summary.json")->required();

  // ---- vbc report
  CLI::App* report_cmd = app.add_subcommand(
      "report", "One self-contained HTML page (images embedded, no network): metrics table, per-frame plots, "
                "retrieval timeline and share of sequence-to-sequence frames, frame strips with error heat maps, "
                "timings, effective options");
  ReportOptions report_options;
  ReportInputs report_inputs;
  std::vector<std::string> report_result_specs;
  std::string report_eval, report_truth, report_plan, report_frames, report_out;
  report_cmd->add_option("--eval", report_eval, "Eval folder (vbc eval -o DIR): summary.json, per_frame_<mode>.csv")->required()->check(CLI::ExistingDirectory);
  report_cmd->add_option("--truth", report_truth, "Ground-truth folder (vbc studio render); its backdrop/ is used for display")->required()->check(CLI::ExistingDirectory);
  report_cmd->add_option("--result", report_result_specs, "name=FOLDER (or FOLDER) of a vbc synth output, in display order; repeat per mode (default: the eval summary's modes and result paths)");
  report_cmd->add_option("--plan", report_plan, "plan.json (vbc retrieve) for the timeline, the share of frames and the retrieval options (optional)");
  report_cmd->add_option("--frames", report_frames, "Frames shown as image strips, e.g. 0,30,60 (default: --auto-frames evenly spaced plus the lowest full PSNR)");
  report_cmd->add_option("--auto-frames", report_options.auto_frames, "Evenly spaced frames shown when --frames is not given")->capture_default_str();
  report_cmd->add_option("--title", report_options.title, "Page title (default: \"vbc report\")");
  report_cmd->add_option("--tile-height", report_options.tile_height, "Height of each image in the frame strips, pixels")->capture_default_str();
  report_cmd->add_option("--heat-max", report_options.heat_max_error, "Error at the top of the heat maps' colour scale, 8-bit units")->capture_default_str();
  report_cmd->add_option("-o,--output", report_out, "Output file, e.g. report.html (written atomically)")->required();

  // ---- vbc compare
  CLI::App* compare_cmd = app.add_subcommand("compare", "Side-by-side mp4 of frame folders (truth | full | ...), each tile labelled");
  CompareVideoOptions compare_options;
  std::vector<std::string> compare_specs;
  compare_cmd->add_option("--input", compare_specs, "label=FOLDER (or FOLDER: label = folder name) of frames, left to right; repeatable")->required();
  compare_cmd->add_option("--fps", compare_options.fps, "Frame rate of the video")->capture_default_str();
  compare_cmd->add_option("--scale", compare_options.tile_scale, "Size of each tile relative to the frames, (0, 1]")->capture_default_str();
  int compare_frame = -1;
  std::string compare_crop;
  compare_cmd->add_option("--crop", compare_crop, "Show only this region of the frames: WxH+X+Y (pixels)");
  compare_cmd->add_option("--frame", compare_frame, "Write only this frame as an image (.png/.jpg) instead of the video");
  compare_cmd->add_option("-o,--output", out_file, "Output video (.mp4, H.264) or, with --frame, image; written atomically")->required();

  // ---- vbc demo
  CLI::App* demo_cmd = app.add_subcommand(
      "demo", "The whole method on the sample actor from Debian's assimp-testmodels: studio database, Boxing_Toes "
              "from an orbiting camera, full/static/best-frame vs ground truth, video.mp4, compare.mp4, report.html");
  DemoOptions demo_options;
  demo_cmd->add_option("-o,--output", demo_options.output, "Output folder (a rerun reuses its actor and finishes its database)")->capture_default_str();
  demo_cmd->add_option("--db-frames", demo_options.database_frames, "Frames per basic motion in the database (30 fps)")->capture_default_str();
  demo_cmd->add_option("--directions", demo_options.directions, "Directions each basic motion is performed in")->capture_default_str();
  demo_cmd->add_option("--query-frames", demo_options.query_frames, "Target frames of the Boxing_Toes query (30 fps)")->capture_default_str();

  // ---- vbc camera ...
  CLI::App* camera_cmd = app.add_subcommand("camera", "Camera calibrations and camera paths");
  camera_cmd->require_subcommand(1);
  CLI::App* path_cmd = camera_cmd->add_subcommand("path", "Write a camera path preset as JSON");
  std::string preset = "orbit";
  OrbitPathOptions orbit;
  FixedPathOptions fixed;
  DollyPathOptions dolly;
  std::vector<double> center = {0, 1.0, 0};
  double radius = 3.5, height = 1.4, duration = 4.0, fov = 40;
  path_cmd->add_option("--preset", preset, "fixed, orbit or dolly")->capture_default_str();
  path_cmd->add_option("--center", center, "Point looked at (x y z), metres")->expected(3)->capture_default_str();
  path_cmd->add_option("--radius", radius, "Distance from the centre, metres (dolly: start distance)")->capture_default_str();
  path_cmd->add_option("--height", height, "Camera height, metres")->capture_default_str();
  path_cmd->add_option("--duration", duration, "Seconds (orbit: one turn; dolly: the move)")->capture_default_str();
  path_cmd->add_option("--fov", fov, "Vertical field of view, degrees")->capture_default_str();
  path_cmd->add_option("-o,--output", out_file, "Output camera path (.json)")->required();

  CLI::App* convert = camera_cmd->add_subcommand("convert", "Convert calibrations between vbc JSON and EasyMocap YAML");
  std::string calib_in;
  convert->add_option("input", calib_in, "cameras.json, intri.yml or a folder with intri.yml + extri.yml")->required()->check(CLI::ExistingPath);
  convert->add_option("-o,--output", out_file, "cameras.json, or a folder for intri.yml + extri.yml")->required();

  CLI::App* calib_info = camera_cmd->add_subcommand("info", "List the cameras of a calibration");
  calib_info->add_option("input", calib_in, "cameras.json, intri.yml or a folder")->required()->check(CLI::ExistingPath);
  calib_info->add_flag("--json", json, "Print JSON");

  // ---- vbc slurm ...
  CLI::App* slurm_cmd = app.add_subcommand("slurm", "Run a capture, tracking, segmentation or synthesis on a Slurm cluster: a job array of N shards (--shard I/N) and a merge or assembly job after it (docs/cluster.md)");
  slurm_cmd->require_subcommand(1);
  SlurmOptions slurm_options;
  std::vector<CLI::App*> slurm_runs;
  for (const char* kind : {"capture", "track", "segment", "synth"}) {
    const std::string k = kind;
    const std::string command = k == "capture" ? "studio capture" : k == "segment" ? "db segment DB" : k;
    const std::string target = k == "track" ? "its --db" : k == "segment" ? "its database DB, first," : "its -o";
    CLI::App* c = slurm_runs.emplace_back(slurm_cmd->add_subcommand(kind, fmt::format("vbc {} ARGS... in --tasks array tasks, then its merge or assembly; ARGS are the command's own options ({} names the target, TARGET/slurm/ gets the scripts and logs)", command, target)));
    c->allow_extras();
    c->add_option("--tasks", slurm_options.tasks, "Array tasks: the shards N")->required();
    c->add_option("--partition", slurm_options.partition, "Slurm partition (default: the cluster's)");
    c->add_option("--time", slurm_options.time, "Time limit per task, e.g. 1:00:00");
    c->add_option("--mem", slurm_options.mem, "Memory per task, e.g. 4G");
    c->add_option("--cpus-per-task", slurm_options.cpus_per_task, "CPUs per task (vbc's threads)");
    c->add_flag("--dry-run", slurm_options.dry_run, "Write the sbatch scripts, submit nothing");
  }
  CLI::App* slurm_status = slurm_cmd->add_subcommand("status", "Progress of a vbc slurm run from its staging area: each shard done, incomplete (running or killed) or not started, and the merge or assembly");
  slurm_status->add_option("target", out_file, "The run's target: the database (capture, track, segment) or the synth output folder")->required()->check(CLI::ExistingDirectory);
  slurm_status->add_flag("--json", json, "Print JSON");

  // Every subcommand's help names the global options, which go before the subcommand.
  std::function<void(CLI::App*)> add_footer = [&](CLI::App* parent) {
    for (CLI::App* c : parent->get_subcommands({})) {
      c->footer("Global options (before the command): --threads N (0 = all cores), --log-level LEVEL; see vbc --help.");
      add_footer(c);
    }
  };
  add_footer(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every usage error (unknown flag, missing file, ...) exits 2, like
    // bad input found later.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    LogToStderr();
    SetLogLevel(log_level);
    spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
    ThreadLimit thread_limit(threads);
    Timer timer;

    if (*build) {
      ActorBuildSummary summary;
      Actor actor;
      if (sample) {
        if (!mesh_file.empty() || !joints_file.empty()) throw InputError("--sample builds the sample actor; drop --mesh/--joints");
        VBC_LOG_INFO("building the sample actor from {}", sample_options.mesh_file.string());
        actor = BuildSampleActor(sample_options, &summary);
      } else {
        if (mesh_file.empty() || joints_file.empty()) throw InputError("actor build needs --sample, or both --mesh and --joints");
        ActorBuildOptions options = sample_options.build;
        actor = BuildActorFromMesh(options, mesh_file, joints_file, &summary);
      }
      SaveActorGlb(actor, out_file);
      VBC_LOG_INFO("bone heat: {}", summary.bone_heat.ToString());
      VBC_LOG_INFO("wrote {} ({} vertices, {} joints) in {:.1f} s", out_file, actor.mesh.num_vertices(),
                   actor.skeleton.num_joints(), timer.ElapsedSeconds());
    } else if (*import) {
      const Actor actor = ImportRiggedActor(import_options, import_file);
      SaveActorGlb(actor, out_file);
      VBC_LOG_INFO("wrote {} ({} vertices, {} joints)", out_file, actor.mesh.num_vertices(), actor.skeleton.num_joints());
    } else if (*info) {
      const Actor actor = LoadActor(info_file);
      PrintJsonOrText(json, ActorInfoJson(actor), ActorInfoText(actor));
    } else if (*fit) {
      const FitActorSummary summary = FitActorToDatabase(fit_options, fit_db);
      PrintJsonOrText(json, summary.ToJson(), summary.ToText());
    } else if (*motion_info) {
      const Motion motion = ImportMotion(MotionImportOptions{}, motion_file);
      PrintJsonOrText(json, MotionInfoJson(motion), MotionInfoText(motion));
    } else if (*retarget) {
      const Actor actor = LoadActor(actor_file);
      RetargetSummary summary;
      const Motion motion = LoadMotionForActor(actor, motion_file, joint_map, fps, frames, &summary);
      if (fs::path(out_file).extension() == ".json") {
        WriteJsonFile(out_file, summary.ToJson());
      } else {
        WriteBvh(out_file, motion);
      }
      PrintJsonOrText(json, summary.ToJson(), summary.ToText());
      VBC_LOG_INFO("wrote {} ({} frames at {:g} fps)", out_file, motion.num_frames(), motion.fps);
    } else if (*preview) {
      const Actor actor = LoadActor(actor_file);
      RetargetSummary retarget_summary;
      const Motion motion = LoadMotionForActor(actor, motion_file, joint_map, fps, "", &retarget_summary);
      preview_options.view = PreviewViewFromString(view);
      preview_options.shading = PreviewShadingFromString(shading);
      preview_options.cell_height = static_cast<int>(1.4 * preview_options.cell_width);
      if (!camera_file.empty()) preview_options.camera_path = ReadCameraPath(camera_file);
      PreviewSummary summary;
      const cv::Mat sheet = RenderPreviewSheet(preview_options, actor, motion, &summary);
      WriteImage(out_file, sheet);
      VBC_LOG_INFO("wrote {} ({} frames of {}; lowest vertex at {:.3f} m) in {:.1f} s", out_file, summary.cells,
                   motion.num_frames(), summary.min_vertex_height_m, timer.ElapsedSeconds());
    } else if (*query_create) {
      const Actor actor = LoadActor(actor_file);
      int w = 0, h = 0;
      ParseImageSize(size, "--size", &w, &h);
      query_options.width = w;
      query_options.height = h;
      query_options.joint_map_file = joint_map;
      const Query query = CreateQuery(query_options, actor, motion_file, camera_path_spec);
      WriteQuery(out_file, query);
      const QueryEvaluation eval = EvaluateQuery(query, actor);
      VBC_LOG_INFO("wrote {}: {} frames at {:g} fps, {}x{}, camera {}{}", out_file, eval.frames.size(), query.fps,
                   w, h, camera_path_spec, eval.camera_path_held ? " (the path ends early: its last pose is held)" : "");
    } else if (*capture) {
      const Actor actor = LoadActor(actor_file);
      capture_options.motions = capture_motions;
      capture_options.in_place = !travel;
      if (!capture_size.empty()) ParseImageSize(capture_size, "--size", &capture_options.width, &capture_options.height);
      capture_options.images.format = ImageFormatFromName(image_format);
      if (!capture_shard.empty()) capture_options.shard = ParseShardSpec(capture_shard);
      const CaptureSummary summary = CaptureDatabase(capture_options, actor, out_file);
      std::cout << "capture: " << summary.ToText() << "\n";
      const Database db = Database::Open(capture_options.shard.sharded() ? ShardFolder(out_file, ShardKind::kCapture, capture_options.shard) : fs::path(out_file), /*read_only=*/true);
      std::cout << DatabaseInfoText(db);
    } else if (*render) {
      gt_options.write_video = !no_video;
      const Actor actor = LoadActor(actor_file);
      gt_options.query_dir = fs::absolute(query_file).parent_path();
      const GroundTruthSummary summary = RenderGroundTruth(gt_options, actor, ReadQuery(query_file), out_file);
      VBC_LOG_INFO("wrote {} ground-truth frames ({}x{}) to {} ({:.1f} ms/frame){}", summary.frames, summary.width,
                   summary.height, out_file, summary.ms_per_frame,
                   summary.camera_path_held ? "; the camera path ends early and holds its last pose" : "");
    } else if (*db_info) {
      const Database db = Database::Open(db_dir, /*read_only=*/true);
      PrintJsonOrText(json, DatabaseInfoJson(db), DatabaseInfoText(db));
    } else if (*db_verify) {
      VerifyOptions verify_options;
      verify_options.decode_images = !presence_only;
      const VerifyReport report = VerifyDatabase(db_dir, verify_options);
      PrintJsonOrText(json, report.ToJson(), report.ToText());
      if (!report.ok()) return 1;
    } else if (*db_merge) {
      const MergeSummary summary = MergeDatabaseShards(merge_options, db_dir);
      PrintJsonOrText(json, summary.ToJson(), summary.ToText());
    } else if (*db_import) {
      import_capture.store.format = ImageFormatFromName(import_format);
      const ImportTakesSummary summary = ImportTakes(import_capture, import_keypoints, out_file);
      for (const ImportSummary& take : summary.imported)
        for (const std::string& note : take.notes) VBC_LOG_WARN("{}", note);
      std::cout << summary.ToJson().dump(2) << "\n";
    } else if (*db_poses) {
      pose_export.which = PoseKindFromName(pose_which);
      const PoseExportSummary summary = ExportDatabasePoses(pose_export, db_dir, out_file);
      VBC_LOG_INFO("wrote {}: {}", fs::path(out_file).string(), summary.ToText());
    } else if (*db_check) {
      const TrackingCheck check = CheckTracking(check_options, db_dir);
      PrintJsonOrText(json, check.ToJson(), check.ToText());
    } else if (*db_export) {
      std::cout << ExportDatabase(export_options, db_dir, out_file).ToJson().dump(2) << "\n";
    } else if (*db_segment) {
      segment_options.prior = PriorModeFromName(segment_prior);
      if (!segment_shard.empty()) segment_options.shard = ParseShardSpec(segment_shard);
      const SegmentDatabaseSummary summary = SegmentDatabase(segment_options, db_dir);
      if (json) {
        std::cout << summary.ToJson().dump(2) << "\n";
      } else {
        std::cout << summary.ToText();
      }
    } else if (*db_overlay) {
      overlay_options.frames = overlay_frames;
      for (const fs::path& p : WriteTrackingOverlays(overlay_options, db_dir, out_file)) std::cout << p.string() << "\n";
    } else if (*track_cmd) {
      if (!track_shard.empty()) track_options.shard = ParseShardSpec(track_shard);
      const TrackDatabaseSummary summary = TrackDatabase(track_options, track_db);
      Json j = summary.ToJson();
      std::string text = summary.ToText();
      if (track_errors) {
        const TrackingErrorSummary errors = TrackingErrors(track_db);
        j["errors"] = errors.ToJson();
        text += errors.ToText();
      }
      PrintJsonOrText(json, j, text);
    } else if (*retrieve_cmd) {
      retrieve_options.threads = threads;
      ro.blend_holds = !no_blend_holds;
      const Plan plan = RunRetrieve(retrieve_options);
      std::cout << PlanText(plan, false);
      VBC_LOG_INFO("wrote {}: {} frames, {} sequence-to-sequence, {} frame-to-sequence, {} sequences, {:.3f} ms/frame",
                   retrieve_options.output.string(), plan.num_frames(), plan.NumSequenceFrames(),
                   plan.NumFrameToSequenceFrames(), plan.sequences.size(), plan.run.ms_per_frame.value_or(0));
    } else if (*plan_show) {
      const Plan plan = ReadPlan(plan_file);
      PrintJsonOrText(json, PlanToJson(plan)["summary"], PlanText(plan, per_frame));
      if (!out_file.empty()) {
        WritePlanTimeline(PlanTimelineOptions{}, plan, out_file);
        VBC_LOG_INFO("wrote {}", out_file);
      }
    } else if (*synth_cmd && synth_assemble) {
      const Json summary = AssembleSynth({synth_options.output, !no_video, synth_options.overwrite});
      VBC_LOG_INFO("assembled {} frames of {} ranges in {}", summary["frames"].get<int>(), summary["assembled_from"].get<int>(), synth_options.output.string());
    } else if (*synth_cmd || *run_cmd) {
      synth_options.threads = threads;
      ApplySynthOptionsFile(synth_options_file, &synth_options);
      SynthOptions& so = synth_options.synth;
      so.mode = SynthModeFromString(synth_mode);
      synth_options.write_video = !no_video;
      // The switches override the options file.
      if (no_color_adjust) so.body.color_adjust = false;
      if (no_temporal_blend) so.transition.enabled = false;
      if (transition_flow) so.transition.flow = true;
      if (no_color_match) so.color_match.enabled = false;
      if (no_head) so.head.enabled = false;
      if (no_relight) so.relight.enabled = false;
      if (no_part_lighting) so.relight.per_part = false;
      if (debug_layers) so.debug_layers = true;
      if (*synth_cmd && synth_options.plan.empty()) throw InputError("vbc synth: --plan is required (or --assemble -o OUT)");
      if (!synth_shard.empty()) synth_options.shard = ParseShardSpec(synth_shard);
      if (*run_cmd) {
        ro.blend_holds = !no_blend_holds;
        RetrieveForRun(ro, run_db, run_query, run_actor, threads, &synth_options);
      }
      const Json summary = RunSynth(synth_options);
      VBC_LOG_INFO("wrote {} frames ({}) to {} ({:.1f} ms/frame)", summary["frames"].get<int>(),
                   summary["mode"].get<std::string>(), synth_options.output.string(),
                   summary["ms_per_frame"].get<double>());
    } else if (*holdout_cmd) {
      holdout_options.threads = threads;
      RunHoldout(holdout_options);
    } else if (*eval_cmd) {
      if (result_specs.empty() || truth_dir.empty() || out_file.empty())
        throw InputError("", "vbc eval", "--result, --truth and -o are required (or vbc eval holdout ...)");
      const EvalSummary summary = RunEvalCommand(eval_options, result_specs, truth_dir, out_file);
      std::cout << EvalSummaryText(summary);
    } else if (*report_cmd) {
      report_inputs.eval_dir = report_eval;
      report_inputs.truth = report_truth;
      report_inputs.plan = report_plan;
      for (const std::string& spec : report_result_specs) report_inputs.results.push_back(ParseResultSpec(spec));
      if (!report_frames.empty()) report_options.frames = ParseFrameList(report_frames, "--frames");
      const ReportSummary summary = WriteReport(report_options, report_inputs, report_out);
      for (const std::string& note : summary.notes) VBC_LOG_WARN("report: {}", note);
      std::string frames_text;
      for (const int f : summary.frames) frames_text += (frames_text.empty() ? "" : ",") + std::to_string(f);
      VBC_LOG_INFO("wrote {} ({:.1f} MB, {} images, frames {}) in {:.1f} s", summary.file.string(), summary.bytes / 1e6,
                   summary.images, frames_text, summary.seconds);
    } else if (*compare_cmd) {
      std::vector<std::pair<std::string, fs::path>> inputs;
      for (const std::string& spec : compare_specs) inputs.push_back(ParseResultSpec(spec));
      if (!compare_crop.empty()) compare_options.crop = ParseCrop(compare_crop, "--crop");
      if (compare_frame >= 0) {
        WriteCompareImage(compare_options, inputs, compare_frame, out_file);
        VBC_LOG_INFO("wrote {}: frame {}, {} tiles", out_file, compare_frame, inputs.size());
      } else {
        const int frames = WriteCompareVideo(compare_options, inputs, out_file);
        VBC_LOG_INFO("wrote {}: {} frames, {} tiles", out_file, frames, inputs.size());
      }
    } else if (*demo_cmd) {
      demo_options.threads = threads;
      RunDemo(demo_options);
    } else if (*path_cmd) {
      const CameraPath path = PresetCameraPath(preset, Vec3d(center[0], center[1], center[2]), radius, height, duration,
                                               fov, fixed, orbit, dolly);
      WriteCameraPath(out_file, path);
      VBC_LOG_INFO("wrote {}", out_file);
    } else if (*convert) {
      const std::vector<Camera> cameras = ReadCameras(calib_in);
      if (fs::path(out_file).extension() == ".json") {
        WriteCamerasJson(out_file, cameras);
      } else {
        WriteCamerasEasyMocap(cameras, fs::path(out_file) / "intri.yml", fs::path(out_file) / "extri.yml");
      }
      VBC_LOG_INFO("wrote {} camera(s) to {}", cameras.size(), out_file);
    } else if (*slurm_status) {
      return SlurmStatusCommand({out_file, json});
    } else if (*slurm_cmd) {
      for (CLI::App* c : slurm_runs) {
        if (!*c) continue;
        slurm_options.kind = SlurmKindFromName(c->get_name());
        slurm_options.args = c->remaining();
        return SlurmSubmitCommand(slurm_options);
      }
    } else if (*calib_info) {
      const std::vector<Camera> cameras = ReadCameras(calib_in);
      PrintJsonOrText(json, CamerasJson(cameras), CamerasText(cameras));
    }
  } catch (const InputError& e) {
    std::fprintf(stderr, "vbc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vbc: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
