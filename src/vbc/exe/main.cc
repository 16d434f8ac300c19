// The `vbc` command line. Only argument parsing lives here: one function per command group
// declares its subcommands' options into a plain options struct (commands_*.h) and registers the
// function (commands_*.cc) that runs it with them. main() parses, then runs the selected command.
// (CLI11 is included in this translation unit only: it costs seconds of compile time per file.)
#include <CLI/CLI.hpp>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "vbc/exe/commands_actor.h"
#include "vbc/exe/commands_camera.h"
#include "vbc/exe/commands_db.h"
#include "vbc/exe/commands_eval.h"
#include "vbc/exe/commands_studio.h"
#include "vbc/exe/commands_synth.h"
#include "vbc/exe/slurm_command.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"

using namespace vbc;

namespace {

// The options of `vbc` itself, before the subcommand.
struct GlobalArgs {
  std::string log_level = "info";
  int threads = 0;  // 0 = all cores
};

// The selected command with its parsed options; returns the exit code.
using Action = std::function<int()>;

// When the command line selects `command`, `*action` becomes `run`: main runs it after parsing,
// inside its error handling.
void OnSelected(CLI::App* command, Action* action, Action run) {
  command->callback([action, run = std::move(run)] { *action = run; });
}

// ---- vbc actor ...
void AddActorCommands(CLI::App& app, Action* action) {
  CLI::App* actor_cmd = app.add_subcommand("actor", "Build, import and inspect actors (.glb)");
  actor_cmd->require_subcommand(1);

  CLI::App* build = actor_cmd->add_subcommand(
      "build", "Build an actor from an unrigged mesh plus a joints file (bone-heat weights), or the sample actor");
  auto b = std::make_shared<ActorBuildArgs>();
  build->add_flag("--sample", b->sample,
                  "The sample actor: Debian's MakeHuman mesh (assimp-testmodels) with vbc's joints, bone-heat "
                  "weights and a painted outfit");
  build->add_option("--mesh", b->mesh_file, "Mesh file Assimp reads (OBJ, glTF, FBX, Collada, ...)")->check(CLI::ExistingFile);
  build->add_option("--joints", b->joints_file, "Joints file (JSON; see data/sample_actor/joints.json)")->check(CLI::ExistingFile);
  build->add_option("--texture-size", b->sample_options.outfit.texture_size, "Sample outfit texture size, pixels")->capture_default_str();
  build->add_option("--seed", b->sample_options.outfit.seed, "Sample outfit random seed")->capture_default_str();
  build->add_option("--heat", b->sample_options.build.bone_heat.heat_constant, "Bone-heat constant c (Baran & Popovic: 1)")->capture_default_str();
  build->add_option("-o,--output", b->output, "Output actor (.glb)")->required();
  OnSelected(build, action, [b] { return ActorBuildCommand(*b); });

  CLI::App* import = actor_cmd->add_subcommand("import", "Import a rigged actor (glTF/GLB, FBX, Collada) into vbc's .glb");
  auto im = std::make_shared<ActorImportArgs>();
  import->add_option("file", im->file, "Rigged, textured asset")->required()->check(CLI::ExistingFile);
  import->add_option("--unit-scale", im->import.unit_scale, "Scale to metres (0.01 for centimetre FBX)")->capture_default_str();
  import->add_option("-o,--output", im->output, "Output actor (.glb)")->required();
  OnSelected(import, action, [im] { return ActorImportCommand(*im); });

  CLI::App* info = actor_cmd->add_subcommand("info", "Summarize an actor (vbc .glb or any rigged asset)");
  auto in = std::make_shared<ActorInfoArgs>();
  info->add_option("file", in->file, "Actor file")->required()->check(CLI::ExistingFile);
  info->add_flag("--json", in->json, "Print a stable JSON object instead of text");
  OnSelected(info, action, [in] { return ActorInfoCommand(*in); });

  CLI::App* fit = actor_cmd->add_subcommand(
      "fit", "Fit a template actor's bone lengths and girths to the person a multi-view database shows (its masks, and keypoints when given); writes an actor vbc track can use");
  auto f = std::make_shared<ActorFitArgs>();
  fit->add_option("--db", f->database, "Database folder (masks and calibration)")->required()->check(CLI::ExistingDirectory);
  fit->add_option("--actor", f->fit.actor_file, "Template actor (.glb or rigged asset): the sample actor, or any imported one")->required()->check(CLI::ExistingFile);
  fit->add_option("-o,--output", f->fit.output, "Fitted actor (.glb)")->required();
  fit->add_option("--frames", f->fit.frames, "Time steps to fit to, spread over the sequences")->capture_default_str();
  fit->add_option("--sequences", f->fit.sequences, "Sequences the time steps come from (default all)");
  fit->add_option("--keypoints", f->fit.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera (limb lengths start from their triangulation)")->check(CLI::ExistingDirectory);
  fit->add_option("--keypoint-model", f->fit.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  fit->add_option("--rounds", f->fit.fit.rounds, "Pose and shape steps alternated")->capture_default_str();
  fit->add_option("--image-scale", f->fit.fit.tracker.image_scale, "Fit on images, masks and keypoints scaled by this, [0, 1]; 0 = auto (the largest side at most 1024 px)")->capture_default_str();
  fit->add_flag("--json", f->json, "Print the summary as JSON");
  OnSelected(fit, action, [f] { return ActorFitCommand(*f); });
}

// ---- vbc motion ..., vbc preview
void AddMotionCommands(CLI::App& app, Action* action) {
  CLI::App* motion_cmd = app.add_subcommand("motion", "Inspect and retarget motion files (BVH, FBX, glTF)");
  motion_cmd->require_subcommand(1);
  CLI::App* motion_info = motion_cmd->add_subcommand("info", "Summarize a motion file");
  auto in = std::make_shared<MotionInfoArgs>();
  motion_info->add_option("file", in->file, "Motion file")->required()->check(CLI::ExistingFile);
  motion_info->add_flag("--json", in->json, "Print a stable JSON object instead of text");
  OnSelected(motion_info, action, [in] { return MotionInfoCommand(*in); });

  CLI::App* retarget = motion_cmd->add_subcommand("retarget", "Retarget a motion onto an actor; writes BVH on the actor's skeleton");
  auto r = std::make_shared<MotionRetargetArgs>();
  retarget->add_option("--actor", r->actor_file, "Actor (.glb)")->required()->check(CLI::ExistingFile);
  retarget->add_option("--motion", r->motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  retarget->add_option("--joint-map", r->joint_map, "JSON {source joint: hub joint or \"\"} for names no table knows")->check(CLI::ExistingFile);
  retarget->add_option("--fps", r->fps, "Resample to this frame rate first (0 = keep)")->capture_default_str();
  retarget->add_option("--frames", r->frames, "Frame range a:b:step of the result");
  retarget->add_option("-o,--output", r->output, "Output .bvh (or .json: retarget summary)")->required();
  retarget->add_flag("--json", r->json, "Print the retarget summary as JSON");
  OnSelected(retarget, action, [r] { return MotionRetargetCommand(*r); });

  CLI::App* preview = app.add_subcommand("preview", "Contact sheet of an actor performing a motion");
  auto p = std::make_shared<PreviewArgs>();
  preview->add_option("--actor", p->actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  preview->add_option("--motion", p->motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  preview->add_option("--joint-map", p->joint_map, "JSON joint map for unknown source joint names")->check(CLI::ExistingFile);
  preview->add_option("--frames", p->preview.frames, "Frames a:b:step of the motion (default: 12 spread over the clip)");
  preview->add_option("--fps", p->fps, "Resample the motion first (0 = keep)")->capture_default_str();
  preview->add_option("--view", p->view, "Tracking view: front, back, left, right, three-quarter")->capture_default_str();
  preview->add_option("--camera", p->camera_file, "Camera path JSON (vbc camera path) instead of the tracking view")->check(CLI::ExistingFile);
  preview->add_option("--shading", p->shading, "texture, parts (body-part colours) or weights (dominant joint)")->capture_default_str();
  preview->add_flag("--skeleton", p->preview.draw_skeleton, "Draw the bones on top");
  preview->add_option("--columns", p->preview.columns, "Cells per row")->capture_default_str();
  preview->add_option("--cell", p->preview.cell_width, "Cell width in pixels (height = 1.4 x width)")->capture_default_str();
  preview->add_option("-o,--output", p->output, "Output image (.png/.jpg)")->required();
  OnSelected(preview, action, [p] { return PreviewCommand(*p); });
}

// ---- vbc query ...
void AddQueryCommands(CLI::App& app, Action* action) {
  CLI::App* query_cmd = app.add_subcommand("query", "Queries: what to synthesize (motion, camera path, fps, size, frames)");
  query_cmd->require_subcommand(1);
  CLI::App* query_create = query_cmd->add_subcommand("create", "Write a query.json; presets are placed around the actor's motion so it stays in frame");
  auto q = std::make_shared<QueryCreateArgs>();
  query_create->add_option("--actor", q->actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  query_create->add_option("--motion", q->motion_file, "Motion file (BVH, FBX, glTF)")->required()->check(CLI::ExistingFile);
  query_create->add_option("--joint-map", q->joint_map, "JSON joint map for unknown source joint names")->check(CLI::ExistingFile);
  query_create->add_option("--camera-path", q->camera_path, "Preset (orbit, fixed, dolly) or a camera path JSON file")->capture_default_str();
  query_create->add_option("--fps", q->query.fps, "Target frame rate (the motion is resampled)")->capture_default_str();
  query_create->add_option("--size", q->size, "Output size WxH")->capture_default_str();
  query_create->add_option("--frames", q->query.frames, "Frames a:b:step of the resampled motion (default: all)");
  query_create->add_option("--fov", q->query.vertical_fov_deg, "Vertical field of view of the presets, degrees")->capture_default_str();
  query_create->add_option("-o,--output", q->output, "Output query (.json)")->required();
  OnSelected(query_create, action, [q] { return QueryCreateCommand(*q); });
}

// ---- vbc studio ...
void AddStudioCommands(CLI::App& app, Action* action) {
  CLI::App* studio_cmd = app.add_subcommand("studio", "The virtual studio: film an actor into a database, render ground truth");
  studio_cmd->require_subcommand(1);
  CLI::App* capture = studio_cmd->add_subcommand(
      "capture", "Film the actor with a rig into a multi-view database (resumable: rerun to finish)");
  auto c = std::make_shared<StudioCaptureArgs>();
  capture->add_option("--actor", c->actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  capture->add_option("--rig", c->capture.rig, "Rig preset (small8, paper12) or a calibration file/folder")->capture_default_str();
  std::string builtin_names;
  for (const std::string& n : BasicMotionNames()) builtin_names += (builtin_names.empty() ? "" : ", ") + n;
  capture->add_option("--motion", c->motions, "builtin:all, builtin:<name> (" + builtin_names + ") or motion files (BVH, FBX, glTF); repeatable")->required();
  capture->add_option("--joint-map", c->capture.joint_map_file, "JSON joint map for motion files")->check(CLI::ExistingFile);
  capture->add_option("--directions", c->capture.directions, "Perform each motion facing N directions (0, 360/N, ...)")->capture_default_str();
  capture->add_option("--frames", c->capture.frames, "Frames per sequence: N (the first N) or a:b:step; default all");
  capture->add_option("--fps", c->capture.fps, "Capture frame rate (0 = the rig's)")->capture_default_str();
  capture->add_option("--size", c->size, "Image size WxH of a preset rig's cameras, same field of view (default: the preset's, paper12 1296x972, small8 640x480)");
  capture->add_flag("--travel", c->travel, "Keep the motions' travel over the floor (default: in place, like a treadmill)");
  capture->add_option("--tracking-noise", c->capture.noise.mean_joint_error_m, "Mean joint error of the stored (tracked) poses, metres")->capture_default_str();
  capture->add_option("--noise-seed", c->capture.noise.seed, "Seed of the tracking errors")->capture_default_str();
  capture->add_option("--seed", c->capture.studio.seed, "Seed of the studio (sensor noise, colour responses)")->capture_default_str();
  capture->add_option("--format", c->image_format, "Image storage: png, jpeg or mp4 (masks are always PNG)")->capture_default_str();
  capture->add_flag("--untracked", c->capture.untracked, "Store no tracked poses: images, masks and calibration as a real studio gives them (track with vbc track); true poses are kept for measuring");
  capture->add_option("--shard", c->shard, "I/N (0-based): film only sequences I, I+N, ... into DB/shards/capture-I-of-N; vbc db merge DB folds the N shards in (docs/cluster.md)");
  capture->add_option("-o,--output", c->output, "Database folder (created, or resumed when it exists)")->required();
  OnSelected(capture, action, [c] { return StudioCaptureCommand(*c); });

  CLI::App* render = studio_cmd->add_subcommand("render", "Ground truth for a query: RGBA frames, masks, mp4");
  auto r = std::make_shared<StudioRenderArgs>();
  render->add_option("--actor", r->actor_file, "Actor (.glb or rigged asset)")->required()->check(CLI::ExistingFile);
  render->add_option("--query", r->query_file, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  render->add_option("--frames", r->ground_truth.frames, "Target frames a:b:step (default all)");
  render->add_flag("--noise", r->ground_truth.sensor_noise, "Add the studio's sensor noise to the truth");
  render->add_flag("--no-video", r->no_video, "Skip video.mp4");
  render->add_flag("--overwrite", r->ground_truth.overwrite, "Replace an earlier ground truth in the output folder (else it is refused): its frames, masks, plates, video and summary are removed first");
  render->add_option("-o,--output", r->output, "Output folder")->required();
  OnSelected(render, action, [r] { return StudioRenderCommand(*r); });
}

// ---- vbc db ...
void AddDbCommands(CLI::App& app, Action* action) {
  CLI::App* db_cmd = app.add_subcommand("db", "Inspect and check multi-view databases");
  db_cmd->require_subcommand(1);
  CLI::App* db_info = db_cmd->add_subcommand("info", "Summarize a database");
  auto in = std::make_shared<DbInfoArgs>();
  db_info->add_option("database", in->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_info->add_flag("--json", in->json, "Print a stable JSON object instead of text");
  OnSelected(db_info, action, [in] { return DbInfoCommand(*in); });

  CLI::App* db_verify = db_cmd->add_subcommand("verify", "Check every file and count; exits 1 on any problem");
  auto v = std::make_shared<DbVerifyArgs>();
  db_verify->add_option("database", v->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_verify->add_flag("--presence-only", v->presence_only, "Check that files exist without decoding them");
  db_verify->add_flag("--json", v->json, "Print the report as JSON");
  OnSelected(db_verify, action, [v] { return DbVerifyCommand(*v); });

  CLI::App* db_import = db_cmd->add_subcommand(
      "import", "Import a real capture (calibration + an image folder or a video per camera) as an untracked database");
  auto im = std::make_shared<DbImportArgs>();
  ImportOptions& ic = im->capture;
  db_import->add_option("--calibration", ic.calibration, "cameras.json, EasyMocap folder/intri.yml, or Qualisys .qca.txt")->required()->check(CLI::ExistingPath);
  db_import->add_option("--images", ic.images, "Folder with one image folder or video (<camera>.mp4) per camera, or one such folder per take (each imported as the sequence of its name)")->required()->check(CLI::ExistingDirectory);
  db_import->add_option("--masks", ic.masks, "Folder with one mask folder or video per camera (default: all 255 until vbc db segment)")->check(CLI::ExistingDirectory);
  db_import->add_option("--background", ic.background, "Clean plates: <camera>.png per camera, or a folder <camera>/ of plates")->check(CLI::ExistingDirectory);
  db_import->add_option("--keypoints", im->keypoints, "OpenPose-style 2D keypoint JSON, one folder per camera: checked against the frames and kept in the database (vbc actor fit and vbc track use them)")->check(CLI::ExistingDirectory);
  db_import->add_option("--sequence", ic.sequence, "Sequence name (one take; a folder of takes names them by their subfolders)")->capture_default_str();
  db_import->add_option("--first-frame", ic.first_frame, "First frame to import")->capture_default_str();
  db_import->add_option("--num-frames", ic.num_frames, "Frames to import (-1 = all)")->capture_default_str();
  db_import->add_option("--fps", ic.fps, "Frame rate (0 = the videos', 25 for image folders)")->capture_default_str();
  db_import->add_option("--size-tolerance", ic.size_tolerance_px, "Accept sources up to N px smaller than the calibration (cropped)")->capture_default_str();
  db_import->add_option("--format", im->image_format, "Image storage: png, jpeg or mp4")->capture_default_str();
  db_import->add_option("--world-up", ic.world_up, "The calibration's up axis (+x ... -z), turned onto vbc's +Y; auto = the cameras' image-up, keep = no change")->capture_default_str();
  db_import->add_option("-o,--output", im->output, "Database folder to create, or to add the sequence to (same calibration)")->required();
  OnSelected(db_import, action, [im] { return DbImportCommand(*im); });

  CLI::App* db_merge = db_cmd->add_subcommand("merge", "Fold the N shards of a sharded capture, track or segment (--shard I/N: DB/shards/<kind>-I-of-N) into the catalog in one transaction, then remove them; refuses missing, incomplete or foreign shards");
  auto m = std::make_shared<DbMergeArgs>();
  db_merge->add_option("database", m->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_merge->add_flag("--keep-shards", m->merge.keep_shards, "Leave the shard folders in place after the merge");
  db_merge->add_flag("--json", m->json, "Print the summary as JSON");
  OnSelected(db_merge, action, [m] { return DbMergeCommand(*m); });

  CLI::App* db_segment = db_cmd->add_subcommand(
      "segment", "Foreground masks from background plates (given, stored, or a temporal median that leaves out the people of the keypoints the database keeps), refined by the tracked mesh when the database is tracked, else by the actor's keypoints; replaces the masks");
  auto s = std::make_shared<DbSegmentArgs>();
  SegmentDatabaseOptions& so = s->segment;
  db_segment->add_option("database", s->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_segment->add_option("--background", so.background, "Clean plates: <camera>.png per camera, or a folder <camera>/ of plate images (stored into the database)")->check(CLI::ExistingDirectory);
  db_segment->add_option("--sequences", so.sequences, "Sequences to segment (default all)");
  db_segment->add_option("--prior", s->prior, "Shape prior: auto (the tracked mesh when tracked, else the kept keypoints' actor region), on (the tracked mesh, required), off (none)")->capture_default_str();
  db_segment->add_option("--actor", so.actor_file, "Actor of the tracked poses (default: DB/actor.glb)")->check(CLI::ExistingFile);
  db_segment->add_option("--median-frames", so.median_frames, "Frames per camera in the temporal median plate (without plates)")->capture_default_str();
  db_segment->add_option("--threshold", so.segmentation.subtraction.threshold_sigmas, "Foreground when this many noise sigmas from the plate")->capture_default_str();
  db_segment->add_flag("!--no-shadows", so.segmentation.subtraction.suppress_shadows, "Do not recognize cast shadows (every change is foreground)");
  db_segment->add_option("--shard", s->shard, "I/N (0-based): segment only sequences I, I+N, ... (of --sequences, else all) into DB/shards/segment-I-of-N, plates and prior decided over all of them; vbc db merge DB folds the N shards in (docs/cluster.md)");
  db_segment->add_flag("--json", s->json, "Print the summary as JSON");
  OnSelected(db_segment, action, [s] { return DbSegmentCommand(*s); });

  CLI::App* db_export = db_cmd->add_subcommand(
      "export", "Write a database out as plain files: EasyMocap calibration, images and masks per sequence and camera, plates, and the vbc db import commands that read it back");
  auto e = std::make_shared<DbExportArgs>();
  db_export->add_option("database", e->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_export->add_option("--sequences", e->export_options.sequences, "Sequences to export (default all)");
  db_export->add_option("-o,--output", e->output, "Output folder (must not exist yet)")->required();
  OnSelected(db_export, action, [e] { return DbExportCommand(*e); });

  CLI::App* db_poses = db_cmd->add_subcommand("poses", "Export a database's stored poses: canonical joints as JSON, or one sequence as BVH");
  auto p = std::make_shared<DbPosesArgs>();
  db_poses->add_option("database", p->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_poses->add_option("--which", p->which, "Which poses: tracked or true")->capture_default_str();
  db_poses->add_option("--sequence", p->pose_export.sequence, "Sequence name (default: all for .json; required for .bvh when there are several)");
  db_poses->add_option("--actor", p->pose_export.actor, "Actor whose skeleton the BVH uses (default: DB/actor.glb)")->check(CLI::ExistingFile);
  db_poses->add_option("-o,--output", p->output, "Output file: .json (canonical joints) or .bvh (full poses)")->required();
  OnSelected(db_poses, action, [p] { return DbPosesCommand(*p); });

  CLI::App* db_overlay = db_cmd->add_subcommand("overlay", "Draw the tracked mesh over a database's images (all cameras of a frame in a row), to check a tracking by eye");
  auto o = std::make_shared<DbOverlayArgs>();
  db_overlay->add_option("database", o->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  db_overlay->add_option("--sequence", o->overlay.sequence, "Sequence name (default: the first)");
  db_overlay->add_option("--frames", o->frames, "Frames a:b:step (default: 4 spread over the sequence)");
  db_overlay->add_option("--tile-height", o->overlay.tile_height, "Height of each camera's tile, pixels")->capture_default_str();
  db_overlay->add_flag("--true", o->overlay.true_pose, "Draw the true pose (virtual studio) instead of the tracked one");
  db_overlay->add_flag("--full-frame", o->overlay.full_frame, "Whole images (default: each tile zoomed onto the mesh)");
  db_overlay->add_option("-o,--output", o->output, "Output folder (one PNG per frame)")->required();
  OnSelected(db_overlay, action, [o] { return DbOverlayCommand(*o); });

  CLI::App* db_check = db_cmd->add_subcommand("check-tracking", "Check a tracking against other tools' measurements of the same footage: tracked joints reprojected onto 2D keypoints (px, per camera) and their distance to 3D markers (cm)");
  auto k = std::make_shared<DbCheckTrackingArgs>();
  TrackingCheckOptions& ko = k->check;
  db_check->add_option("database", k->database, "Database folder (tracked)")->required()->check(CLI::ExistingDirectory);
  db_check->add_option("--sequence", ko.sequence, "Sequence name (default: the only one)");
  db_check->add_option("--keypoints", ko.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera")->check(CLI::ExistingDirectory);
  db_check->add_option("--keypoint-model", ko.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  db_check->add_option("--min-confidence", ko.min_keypoint_confidence, "Keypoints below this confidence are not counted")->capture_default_str();
  db_check->add_option("--markers", ko.markers_file, "3D markers: OpenSim/Pose2Sim .trc, an EasyMocap keypoints3d/ folder, or vbc poses .json (vbc db poses)")->check(CLI::ExistingPath);
  db_check->add_option("--markers-up", ko.markers_up, "Up axis of the TRC relative to the calibration: auto, y, z")->capture_default_str();
  db_check->add_flag("--json", k->json, "Print a JSON object instead of text");
  OnSelected(db_check, action, [k] { return DbCheckTrackingCommand(*k); });
}

// ---- vbc track
void AddTrackCommand(CLI::App& app, Action* action) {
  CLI::App* track_cmd = app.add_subcommand(
      "track", "Performance capture (paper §4): fit the actor's pose to every time step's masks, images (and keypoints, markers); writes the tracked poses into the database (resumable per sequence)");
  auto t = std::make_shared<TrackArgs>();
  TrackDatabaseOptions& to = t->track;
  track_cmd->add_option("--db", t->database, "Database folder")->required()->check(CLI::ExistingDirectory);
  track_cmd->add_option("--actor", to.actor_file, "Actor to track with (.glb; e.g. from vbc actor fit); default the database's actor.glb")->check(CLI::ExistingFile);
  track_cmd->add_option("--sequences", to.sequences, "Sequences to track (default all not tracked yet)");
  track_cmd->add_option("--keypoints", to.keypoints_dir, "OpenPose-style 2D keypoint JSON, one folder per camera")->check(CLI::ExistingDirectory);
  track_cmd->add_option("--keypoint-model", to.keypoint_model, "Keypoint layout: auto, body_25, body_25b, coco")->capture_default_str();
  track_cmd->add_option("--markers", to.markers_file, "3D markers: OpenSim/Pose2Sim .trc, an EasyMocap keypoints3d/ folder, or vbc poses .json (vbc db poses)")->check(CLI::ExistingPath);
  track_cmd->add_option("--markers-up", to.markers_up, "Up axis of the TRC relative to the calibration: auto, y, z")->capture_default_str();
  track_cmd->add_flag("--markers-only", to.markers_only, "From the markers alone (masks, images, keypoints unread): another tool's poses fitted onto the actor as the database's tracked poses");
  track_cmd->add_flag("--replace", to.replace, "Replace the tracked poses the database already has (with --sequences: of those sequences only)");
  track_cmd->add_option("--outer-iterations", to.tracker.outer_iterations, "Correspondence updates per time step")->capture_default_str();
  track_cmd->add_option("--flow-points", to.tracker.flow_points_per_camera, "Surface points followed by optical flow per camera (0 = no appearance term)")->capture_default_str();
  track_cmd->add_option("--image-scale", to.tracker.image_scale, "Track on images, masks and keypoints scaled by this, [0, 1]; 0 = auto (the largest side at most 1024 px)")->capture_default_str();
  track_cmd->add_option("--recover-iou", to.tracker.recover_iou, "Re-initialize a time step whose mean silhouette IoU falls below this")->capture_default_str();
  track_cmd->add_option("--shard", t->shard, "I/N (0-based): track only sequences I, I+N, ... into DB/shards/track-I-of-N; vbc db merge DB folds the N shards in (docs/cluster.md)");
  track_cmd->add_flag("--errors", t->errors, "Afterwards, print the joint error against the database's true poses (virtual studio)");
  track_cmd->add_flag("--json", t->json, "Print the summary as JSON");
  OnSelected(track_cmd, action, [t] { return TrackCommand(*t); });
}

// The retrieval options, shared by `retrieve` and `run`.
void AddRetrievalOptions(CLI::App* c, RetrievalOptions* ro, bool* no_blend_holds) {
  c->add_option("--candidates", ro->num_candidates, "Candidates per target frame, K")->capture_default_str();
  c->add_option("--lambda", ro->lambda, "Weight of the camera distance in D")->capture_default_str();
  c->add_option("--min-length", ro->min_sequence_length, "Shortest sequence-to-sequence match, l")->capture_default_str();
  c->add_option("--alpha-rank", ro->alpha_rank, "Weight of the mean rank in the sequence score")->capture_default_str();
  c->add_option("--theta-vis", ro->theta_vis_factor, "Factor of the frame-to-sequence visibility threshold")->capture_default_str();
  c->add_option("--transition-window", ro->transition_window, "Frames blended where two sequences meet")->capture_default_str();
  c->add_option("--facing-weight", ro->facing_weight, "Weight of the world-facing difference in D (lighting; 0 = the paper's D)")->capture_default_str();
  c->add_option("--head-match", ro->head_match_factor, "Head from the body's match where its face visibility is at least this share of the best head source's (0 = always §5.4's source)")->capture_default_str();
  c->add_option("--alternate-gap", ro->alternate_min_gap, "Frames an alternate keeps from the match and the other alternates of the same database sequence")->capture_default_str();
  c->add_option("--alternates", ro->alternates, "Per target frame, the best candidates of this many other database frames, for full-mode synthesis to average with the match")->capture_default_str();
  c->add_flag("--no-blend-holds", *no_blend_holds, "Blend only where sequences meet (the paper), not at frame-to-sequence holds");
}

// ---- vbc retrieve, vbc plan ...
void AddRetrieveCommands(CLI::App& app, const GlobalArgs& globals, Action* action) {
  CLI::App* retrieve_cmd = app.add_subcommand(
      "retrieve", "Find the database frames to synthesize every target frame from (paper §5) -> plan.json");
  auto r = std::make_shared<RetrieveArgs>();
  RetrieveCommandOptions& ro = r->retrieve;
  retrieve_cmd->add_option("--db", ro.database, "Database folder (vbc studio capture)")->required()->check(CLI::ExistingDirectory);
  retrieve_cmd->add_option("--query", ro.query, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  retrieve_cmd->add_option("--actor", ro.actor, "Actor the database was captured with (default: DB/actor.glb)")->check(CLI::ExistingFile);
  AddRetrievalOptions(retrieve_cmd, &ro.retrieval, &r->no_blend_holds);
  retrieve_cmd->add_option("--timeline", ro.timeline, "Also draw the timeline (.png/.jpg)");
  retrieve_cmd->add_option("-o,--output", ro.output, "Output plan (.json)")->required();
  OnSelected(retrieve_cmd, action, [r, &globals] { return RetrieveCommand(*r, globals.threads); });

  CLI::App* plan_cmd = app.add_subcommand("plan", "Inspect retrieval plans");
  plan_cmd->require_subcommand(1);
  CLI::App* plan_show = plan_cmd->add_subcommand("show", "Print a plan readably; -o draws its timeline (paper Fig. 3)");
  auto p = std::make_shared<PlanShowArgs>();
  plan_show->add_option("plan", p->plan, "plan.json (vbc retrieve)")->required()->check(CLI::ExistingFile);
  plan_show->add_flag("--frames", p->per_frame, "Also one line per target frame");
  plan_show->add_flag("--json", p->json, "Print the plan's summary as JSON");
  plan_show->add_option("-o,--output", p->output, "Timeline picture (.png/.jpg)");
  OnSelected(plan_show, action, [p] { return PlanShowCommand(*p); });
}

// The synthesis options, shared by `synth` and `run`.
void AddSynthOptions(CLI::App* c, SynthArgs* s) {
  c->add_option("--mode", s->mode, "full, static or best-frame")->capture_default_str();
  c->add_option("--frames", s->synth.frames, "Target frames a:b:step (default all); any range gives the same pixels");
  c->add_option("--background", s->synth.background, "Background plate: image, folder of frame_XXXXXX.png (e.g. GT/backdrop), or #rrggbb (default: the colour of the database's plates, else of its images outside the masks)");
  c->add_option("--options", s->options_file, "Tuning options, JSON shaped like summary.json's \"options\" (whole or in part; a summary.json itself gives a result's options back); docs/formats.md lists them")->check(CLI::ExistingFile);
  c->add_flag("--no-color-adjust", s->no_color_adjust, "Do not colour-adjust filling cameras");
  c->add_flag("--no-temporal-blend", s->no_temporal_blend, "Do not blend transition windows");
  c->add_flag("--no-color-match", s->no_color_match, "Do not colour-match new sequences to the previous frame");
  c->add_flag("--no-head", s->no_head, "Warp the head with the body instead of from its own source");
  c->add_flag("--no-relight", s->no_relight, "Copy source colours as lit in the source's pose (no relighting by the database's fitted studio lighting)");
  c->add_flag("--no-part-lighting", s->no_part_lighting, "Fit one studio lighting for the whole body (default: per body part, drawn toward the whole body's)");
  c->add_flag("--debug", s->debug_layers, "Also write debug/ layers (sources, holes, ignored source pixels)");
  c->add_flag("--no-video", s->no_video, "Skip video.mp4");
  c->add_flag("--cache-lighting", s->synth.cache_lighting, "Cache the fitted studio lighting in the database (DB/lighting.json, for every plan of it; default: beside the plan, the database is only read)");
  c->add_flag("--overwrite", s->synth.overwrite, "Replace an earlier synth result in the output folder (else it is refused): its frames, video.mp4, summary.json and debug/ are removed first");
}

// ---- vbc synth, vbc run
void AddSynthCommands(CLI::App& app, const GlobalArgs& globals, Action* action) {
  CLI::App* synth_cmd = app.add_subcommand("synth", "Synthesize the target video from a plan (paper §6): RGBA frames, video.mp4, summary.json");
  CLI::App* run_cmd = app.add_subcommand("run", "retrieve + synth in one go: OUT/plan.json, OUT/plan.png and the video");
  auto s = std::make_shared<SynthArgs>();
  AddSynthOptions(synth_cmd, s.get());
  synth_cmd->add_option("--plan", s->synth.plan, "plan.json (vbc retrieve) (required, but with --assemble)")->check(CLI::ExistingFile);
  synth_cmd->add_option("--shard", s->shard, "I/N (0-based): only the I-th of N contiguous blocks of the frames, into OUT/shards/frames-I-of-N (same pixels); then vbc synth --assemble -o OUT");
  synth_cmd->add_flag("--assemble", s->assemble, "Assemble OUT from its N frame ranges (OUT/shards/frames-I-of-N, all complete): frames, video.mp4 and summary.json as one run writes them");
  synth_cmd->add_option("--db", s->synth.database, "Database folder (default: the plan's)")->check(CLI::ExistingDirectory);
  synth_cmd->add_option("--actor", s->synth.actor, "Actor (default: DB/actor.glb)")->check(CLI::ExistingFile);
  synth_cmd->add_option("-o,--output", s->synth.output, "Output folder")->required();
  OnSelected(synth_cmd, action, [s, &globals] { return SynthCommand(*s, globals.threads); });

  auto r = std::make_shared<RunArgs>();
  AddSynthOptions(run_cmd, &r->synth);
  run_cmd->add_option("--db", r->database, "Database folder (vbc studio capture)")->required()->check(CLI::ExistingDirectory);
  run_cmd->add_option("--query", r->query, "query.json (vbc query create)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("--actor", r->actor, "Actor the database was captured with (default: DB/actor.glb)")->check(CLI::ExistingFile);
  AddRetrievalOptions(run_cmd, &r->retrieval, &r->no_blend_holds);
  run_cmd->add_option("-o,--output", r->synth.synth.output, "Output folder")->required();
  OnSelected(run_cmd, action, [r, &globals] { return RunCommand(*r, globals.threads); });
}

// ---- vbc eval, vbc eval holdout
void AddEvalCommands(CLI::App& app, const GlobalArgs& globals, Action* action) {
  CLI::App* eval_cmd = app.add_subcommand(
      "eval", "Compare results with ground truth: PSNR, SSIM, detail ratio, FLIP, head PSNR/SSIM/detail, tOF, tDE");
  auto e = std::make_shared<EvalArgs>();
  eval_cmd->require_subcommand(0, 1);
  eval_cmd->add_option("--result", e->results, "name=FOLDER (or FOLDER); repeat to compare modes (required)");
  eval_cmd->add_option("--truth", e->truth, "Ground-truth folder (vbc studio render) (required)")->check(CLI::ExistingDirectory);
  eval_cmd->add_option("--dilation", e->eval.metrics.region_dilation_px, "Actor region: union of masks dilated by this many pixels")->capture_default_str();
  eval_cmd->add_option("--psnr-cap", e->eval.metrics.psnr_cap_db, "PSNR reported for identical frames, dB")->capture_default_str();
  eval_cmd->add_option("--zone-rim", e->eval.metrics.zone_rim_px,
                       "tDE by zone: the rim is this many pixels inside the truth mask's edge (summary.json tde_zones)")
      ->capture_default_str();
  eval_cmd->add_option("--flip-ppd", e->eval.flip.pixels_per_degree,
                       "FLIP: pixels per degree of the viewer (67 = the paper's 0.7 m wide 3840-pixel monitor at 0.7 m)")
      ->capture_default_str();
  eval_cmd->add_option("-o,--output", e->output, "Output folder: per-frame CSV, summary.json, metrics.png (required)");
  CLI::App* holdout_cmd = eval_cmd->add_subcommand(
      "holdout", "Judge vbc on a camera it never saw: the database's own tracked poses synthesized from camera C's calibration without C's images (full, static, best-frame), compared with C's images");
  // `vbc eval holdout` selects eval too: eval runs only without it.
  eval_cmd->callback([action, e, holdout_cmd] {
    if (!*holdout_cmd) *action = [e] { return EvalCommand(*e); };
  });
  auto h = std::make_shared<HoldoutOptions>();
  holdout_cmd->add_option("--db", h->database, "Database folder (tracked)")->required()->check(CLI::ExistingDirectory);
  holdout_cmd->add_option("--camera", h->camera, "The held-out camera's name")->required();
  holdout_cmd->add_option("--sequence", h->sequence, "The query's sequence (default: the first)");
  holdout_cmd->add_option("--frames", h->frames, "Query frames a:b of the sequence (default: the held-out frames, else all)");
  holdout_cmd->add_option("--holdout-frames", h->holdout_frames, "Time steps a:b removed from the database for every camera (novel pose)");
  holdout_cmd->add_option("-o,--output", h->output, "Output folder: source_db/, truth/, plan.json, full/ static/ best-frame/, eval/, report.html, summary.json")->required();
  OnSelected(holdout_cmd, action, [h, &globals] { return HoldoutCommand(*h, globals.threads); });
}

// ---- vbc report, vbc compare, vbc demo
void AddReportCommands(CLI::App& app, const GlobalArgs& globals, Action* action) {
  CLI::App* report_cmd = app.add_subcommand(
      "report", "One self-contained HTML page (images embedded, no network): metrics table, per-frame plots, "
                "retrieval timeline and share of sequence-to-sequence frames, frame strips with error heat maps, "
                "timings, effective options");
  auto r = std::make_shared<ReportArgs>();
  report_cmd->add_option("--eval", r->eval, "Eval folder (vbc eval -o DIR): summary.json, per_frame_<mode>.csv")->required()->check(CLI::ExistingDirectory);
  report_cmd->add_option("--truth", r->truth, "Ground-truth folder (vbc studio render); its backdrop/ is used for display")->required()->check(CLI::ExistingDirectory);
  report_cmd->add_option("--result", r->results, "name=FOLDER (or FOLDER) of a vbc synth output, in display order; repeat per mode (default: the eval summary's modes and result paths)");
  report_cmd->add_option("--plan", r->plan, "plan.json (vbc retrieve) for the timeline, the share of frames and the retrieval options (optional)");
  report_cmd->add_option("--frames", r->frames, "Frames shown as image strips, e.g. 0,30,60 (default: --auto-frames evenly spaced plus the lowest full PSNR)");
  report_cmd->add_option("--auto-frames", r->report.auto_frames, "Evenly spaced frames shown when --frames is not given")->capture_default_str();
  report_cmd->add_option("--title", r->report.title, "Page title (default: \"vbc report\")");
  report_cmd->add_option("--tile-height", r->report.tile_height, "Height of each image in the frame strips, pixels")->capture_default_str();
  report_cmd->add_option("--heat-max", r->report.heat_max_error, "Error at the top of the heat maps' colour scale, 8-bit units")->capture_default_str();
  report_cmd->add_option("-o,--output", r->output, "Output file, e.g. report.html (written atomically)")->required();
  OnSelected(report_cmd, action, [r] { return ReportCommand(*r); });

  CLI::App* compare_cmd = app.add_subcommand("compare", "Side-by-side mp4 of frame folders (truth | full | ...), each tile labelled");
  auto c = std::make_shared<CompareArgs>();
  compare_cmd->add_option("--input", c->inputs, "label=FOLDER (or FOLDER: label = folder name) of frames, left to right; repeatable")->required();
  compare_cmd->add_option("--fps", c->compare.fps, "Frame rate of the video")->capture_default_str();
  compare_cmd->add_option("--scale", c->compare.tile_scale, "Size of each tile relative to the frames, (0, 1]")->capture_default_str();
  compare_cmd->add_option("--crop", c->crop, "Show only this region of the frames: WxH+X+Y (pixels)");
  compare_cmd->add_option("--frame", c->frame, "Write only this frame as an image (.png/.jpg) instead of the video");
  compare_cmd->add_option("-o,--output", c->output, "Output video (.mp4, H.264) or, with --frame, image; written atomically")->required();
  OnSelected(compare_cmd, action, [c] { return CompareCommand(*c); });

  CLI::App* demo_cmd = app.add_subcommand(
      "demo", "The whole method on the sample actor from Debian's assimp-testmodels: studio database, Boxing_Toes "
              "from an orbiting camera, full/static/best-frame vs ground truth, video.mp4, compare.mp4, report.html");
  auto d = std::make_shared<DemoOptions>();
  demo_cmd->add_option("-o,--output", d->output, "Output folder (a rerun reuses its actor and finishes its database)")->capture_default_str();
  demo_cmd->add_option("--db-frames", d->database_frames, "Frames per basic motion in the database (30 fps)")->capture_default_str();
  demo_cmd->add_option("--directions", d->directions, "Directions each basic motion is performed in")->capture_default_str();
  demo_cmd->add_option("--query-frames", d->query_frames, "Target frames of the Boxing_Toes query (30 fps)")->capture_default_str();
  OnSelected(demo_cmd, action, [d, &globals] { return DemoCommand(*d, globals.threads); });
}

// ---- vbc camera ...
void AddCameraCommands(CLI::App& app, Action* action) {
  CLI::App* camera_cmd = app.add_subcommand("camera", "Camera calibrations and camera paths");
  camera_cmd->require_subcommand(1);
  CLI::App* path_cmd = camera_cmd->add_subcommand("path", "Write a camera path preset as JSON");
  auto p = std::make_shared<CameraPathArgs>();
  path_cmd->add_option("--preset", p->preset, "fixed, orbit or dolly")->capture_default_str();
  path_cmd->add_option("--center", p->center, "Point looked at (x y z), metres")->expected(3)->capture_default_str();
  path_cmd->add_option("--radius", p->radius, "Distance from the centre, metres (dolly: start distance)")->capture_default_str();
  path_cmd->add_option("--height", p->height, "Camera height, metres")->capture_default_str();
  path_cmd->add_option("--duration", p->duration, "Seconds (orbit: one turn; dolly: the move)")->capture_default_str();
  path_cmd->add_option("--fov", p->fov, "Vertical field of view, degrees")->capture_default_str();
  path_cmd->add_option("-o,--output", p->output, "Output camera path (.json)")->required();
  OnSelected(path_cmd, action, [p] { return CameraPathCommand(*p); });

  CLI::App* convert = camera_cmd->add_subcommand("convert", "Convert calibrations between vbc JSON and EasyMocap YAML");
  auto c = std::make_shared<CameraConvertArgs>();
  convert->add_option("input", c->input, "cameras.json, intri.yml or a folder with intri.yml + extri.yml")->required()->check(CLI::ExistingPath);
  convert->add_option("-o,--output", c->output, "cameras.json, or a folder for intri.yml + extri.yml")->required();
  OnSelected(convert, action, [c] { return CameraConvertCommand(*c); });

  CLI::App* calib_info = camera_cmd->add_subcommand("info", "List the cameras of a calibration");
  auto i = std::make_shared<CameraInfoArgs>();
  calib_info->add_option("input", i->input, "cameras.json, intri.yml or a folder")->required()->check(CLI::ExistingPath);
  calib_info->add_flag("--json", i->json, "Print JSON");
  OnSelected(calib_info, action, [i] { return CameraInfoCommand(*i); });
}

// ---- vbc slurm ...
void AddSlurmCommands(CLI::App& app, Action* action) {
  CLI::App* slurm_cmd = app.add_subcommand("slurm", "Run a capture, tracking, segmentation or synthesis on a Slurm cluster: a job array of N shards (--shard I/N) and a merge or assembly job after it (docs/cluster.md)");
  slurm_cmd->require_subcommand(1);
  for (const char* kind : {"capture", "track", "segment", "synth"}) {
    const std::string k = kind;
    const std::string command = k == "capture" ? "studio capture" : k == "segment" ? "db segment DB" : k;
    const std::string target = k == "track" ? "its --db" : k == "segment" ? "its database DB, first," : "its -o";
    CLI::App* c = slurm_cmd->add_subcommand(kind, fmt::format("vbc {} ARGS... in --tasks array tasks, then its merge or assembly; ARGS are the command's own options ({} names the target, TARGET/slurm/ gets the scripts and logs)", command, target));
    auto o = std::make_shared<SlurmOptions>();
    c->allow_extras();
    c->add_option("--tasks", o->tasks, "Array tasks: the shards N")->required();
    c->add_option("--partition", o->partition, "Slurm partition (default: the cluster's)");
    c->add_option("--time", o->time, "Time limit per task, e.g. 1:00:00");
    c->add_option("--mem", o->mem, "Memory per task, e.g. 4G");
    c->add_option("--cpus-per-task", o->cpus_per_task, "CPUs per task (vbc's threads)");
    c->add_flag("--dry-run", o->dry_run, "Write the sbatch scripts, submit nothing");
    OnSelected(c, action, [c, o] {
      o->kind = SlurmKindFromName(c->get_name());
      o->args = c->remaining();
      return SlurmSubmitCommand(*o);
    });
  }
  CLI::App* slurm_status = slurm_cmd->add_subcommand("status", "Progress of a vbc slurm run from its staging area: each shard done, incomplete (running or killed) or not started, and the merge or assembly");
  auto s = std::make_shared<SlurmStatusArgs>();
  slurm_status->add_option("target", s->target, "The run's target: the database (capture, track, segment) or the synth output folder")->required()->check(CLI::ExistingDirectory);
  slurm_status->add_flag("--json", s->json, "Print JSON");
  OnSelected(slurm_status, action, [s] { return SlurmStatusCommand(*s); });
}

// Every subcommand's help names the global options, which go before the subcommand.
void AddFooters(CLI::App* parent) {
  for (CLI::App* c : parent->get_subcommands({})) {
    c->footer("Global options (before the command): --threads N (0 = all cores), --log-level LEVEL; see vbc --help.");
    AddFooters(c);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"vbc: video-based characters. Photo-realistic video of a captured actor performing new "
               "motions from new viewpoints, assembled from a multi-view video database (Xu et al. 2011)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vbc 0.1.0");
  GlobalArgs globals;
  app.add_option("--log-level", globals.log_level, "Logging: trace, debug, info, warn, error, off")->capture_default_str();
  app.add_option("--threads", globals.threads, "Worker threads (0 = all cores)")->capture_default_str();

  Action action;
  AddActorCommands(app, &action);
  AddMotionCommands(app, &action);
  AddQueryCommands(app, &action);
  AddStudioCommands(app, &action);
  AddDbCommands(app, &action);
  AddTrackCommand(app, &action);
  AddRetrieveCommands(app, globals, &action);
  AddSynthCommands(app, globals, &action);
  AddEvalCommands(app, globals, &action);
  AddReportCommands(app, globals, &action);
  AddCameraCommands(app, &action);
  AddSlurmCommands(app, &action);
  AddFooters(&app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version exit 0; every usage error (unknown flag, missing file, ...) exits 2, like
    // bad input found later.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    LogToStderr();
    SetLogLevel(globals.log_level);
    spdlog::set_pattern("[%H:%M:%S] %^%l%$ %v");
    ThreadLimit thread_limit(globals.threads);
    if (action) return action();
  } catch (const InputError& e) {
    std::fprintf(stderr, "vbc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vbc: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
