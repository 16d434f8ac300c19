#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/capture_plan.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <mutex>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/registration.h"
#include "vbc/database/retrieval_views.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/joint_map.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/resample.h"
#include "vbc/motion/retarget.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/raster/visibility.h"
#include "vbc/studio/rig.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/sha256.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void CaptureOptions::Check() const {
  if (motions.empty()) VBC_THROW_INPUT("--motion: at least one motion is needed");
  if (directions < 1 || directions > 36) VBC_THROW_INPUT("--directions {} must be in 1..36", directions);
  if (!(fps >= 0) || !std::isfinite(fps)) VBC_THROW_INPUT("--fps {} must be >= 0", fps);
  if (fps > 0) CheckFrameRate("", "--fps", fps);
  if (width < 0 || height < 0 || (width == 0) != (height == 0) || width > kMaxImageSide || height > kMaxImageSide)
    VBC_THROW_INPUT("--size {}x{}: both must be in 1..{} (or both 0 = the rig's)", width, height, kMaxImageSide);
  if (width > 0 && !IsRigPresetName(rig))
    VBC_THROW_INPUT("--size {}x{} applies to preset rigs only; the calibration '{}' keeps its image sizes", width, height, rig);
  noise.Check();
  studio.Check();
  images.Check();
}

std::string CaptureSummary::ToText() const {
  return fmt::format(
      "{} sequences, {} frames ({} written, {} already present), {} images in {:.1f} s "
      "({:.1f} images/s; rendering {:.1f} s), mean tracking error {:.4f} m",
      sequences, frames_total, frames_written, frames_skipped, images_written, seconds, images_per_second,
      render_seconds, mean_tracking_error_m);
}

nlohmann::json CaptureSummary::ToJson() const {
  return {{"sequences", sequences},         {"frames", frames_total},
          {"frames_written", frames_written}, {"frames_skipped", frames_skipped},
          {"images_written", images_written}, {"seconds", seconds},
          {"render_seconds", render_seconds}, {"images_per_second", images_per_second},
          {"mean_tracking_error_m", mean_tracking_error_m}};
}

namespace {

// ExpandMotionSpecs gives basic motions as bare names ("walk") and files as paths.
std::string MotionLabel(const std::string& spec) {
  if (IsBasicMotionName(spec)) return spec;
  std::string stem = fs::path(spec).stem().string();
  for (char& c : stem) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return stem;
}

Motion LoadSourceMotion(const std::string& spec, double fps) {
  if (IsBasicMotionName(spec)) {
    BasicMotionOptions options;
    options.fps = fps;
    return MakeBasicMotion(spec, options);
  }
  if (!fs::exists(spec)) VBC_THROW_INPUT("--motion '{}': no such file and not builtin:<name>", spec);
  return ResampleMotion(ImportMotion(MotionImportOptions{}, spec), fps);
}

Motion SelectCaptureFrames(const Motion& motion, const std::string& frames) {
  if (frames.empty()) return motion;
  const bool bare_count = frames.find(':') == std::string::npos;
  if (bare_count) {
    // "N": the first N frames (or all, when the clip is shorter).
    FrameRange range = ParseFrameRange("0:" + frames, "--frames");
    range.end = std::min(range.end, motion.num_frames());
    return SelectFrames(motion, range);
  }
  return SelectFrames(motion, ParseFrameRange(frames, "--frames"));
}

// Removes the root's average horizontal velocity (least-squares line through x(t), z(t)).
void RemoveHorizontalDrift(Motion* motion) {
  const int n = motion->num_frames();
  if (n < 2) return;
  const double t_mean = 0.5 * (n - 1);
  Vec3d p_mean = Vec3d::Zero();
  for (const Pose& p : motion->frames) p_mean += p.root_translation;
  p_mean /= n;
  Vec3d num = Vec3d::Zero();
  double den = 0;
  for (int f = 0; f < n; ++f) {
    num += (f - t_mean) * (motion->frames[f].root_translation - p_mean);
    den += (f - t_mean) * (f - t_mean);
  }
  const Vec3d velocity = num / den;  // per frame
  for (int f = 0; f < n; ++f) {
    motion->frames[f].root_translation.x() -= velocity.x() * (f - t_mean);
    motion->frames[f].root_translation.z() -= velocity.z() * (f - t_mean);
  }
}

// Moves the clip horizontally so its mean root position is at x = z = 0.
void Recentre(Motion* motion) {
  if (motion->frames.empty()) return;
  Vec3d mean = Vec3d::Zero();
  for (const Pose& p : motion->frames) mean += p.root_translation;
  mean /= motion->num_frames();
  for (Pose& p : motion->frames) {
    p.root_translation.x() -= mean.x();
    p.root_translation.z() -= mean.z();
  }
}

uint64_t HashName(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Refuses to resume a capture into a database filmed with another actor (the SHA-256 of its
// actor file: actor_captured.glb when `vbc track` replaced actor.glb, else the catalog's record, or
// actor.glb itself for a database made before the record) or stored otherwise (format, quality,
// tracked or not): the frames of two runs would mix.
void CheckCanResume(const Database& db, const CaptureOptions& options, const std::string& actor_name,
                    const std::string& actor_digest) {
  const fs::path& folder = db.folder();
  auto refuse = [&](const std::string& what) {
    throw InputError(folder.string(), "", what + ": resume with the same settings, or capture into another folder");
  };
  const ImageStoreOptions& stored = db.image_options();
  if (stored.format != options.images.format)
    refuse(fmt::format("stores its images as {}, this run asks for --format {}", ImageFormatName(stored.format),
                       ImageFormatName(options.images.format)));
  if (stored.format == ImageFormat::kJpeg && stored.jpeg_quality != options.images.jpeg_quality)
    refuse(fmt::format("stores JPEG quality {}, this run asks for {}", stored.jpeg_quality, options.images.jpeg_quality));
  if (db.tracked() == options.untracked)
    refuse(db.tracked() ? "holds tracked poses, this run is --untracked" : "is untracked, this run stores tracked poses");
  std::string filmed_with = db.actor_digest();
  if (fs::exists(folder / kDatabaseCapturedActorFileName))
    filmed_with = FileSha256Hex(folder / kDatabaseCapturedActorFileName);
  else if (filmed_with.empty() && fs::exists(folder / kDatabaseActorFileName))
    filmed_with = FileSha256Hex(folder / kDatabaseActorFileName);
  if (!filmed_with.empty() && filmed_with != actor_digest)
    refuse(fmt::format("was filmed with another actor than '{}' (actor SHA-256 {}, this run's {})", actor_name,
                       filmed_with, actor_digest));
}

}  // namespace

// The studio films its empty set once per camera, as a real studio shoots clean plates for
// background subtraction (`vbc db segment`): same camera response and sensor noise as the frames.
void WriteMissingPlates(const StudioOptions& studio, const Actor& actor,
                        const std::vector<Camera>& cameras,
                        const std::vector<CameraResponse>& responses, Database* db) {
  StudioOptions empty_set = studio;
  empty_set.hide_actor = true;
  const StudioRenderer renderer(empty_set, actor);
  const Pose rest = RestPose(actor.skeleton);
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (!db->ReadPlate(static_cast<int>(c)).empty()) continue;
    const uint64_t key = HashName("plate") ^ (static_cast<uint64_t>(c) << 48);
    db->WritePlate(static_cast<int>(c), renderer.Render(rest, cameras[c], responses[c], key).image);
  }
}

Json CaptureProvenance(const CaptureOptions& options, double fps, const std::vector<Camera>& cameras) {
  return {{"created_by", "vbc studio capture"},
          {"rig", options.rig},
          {"fps", fps},
          {"width", cameras.front().width},
          {"height", cameras.front().height},
          {"directions", options.directions},
          {"frames", options.frames},
          {"in_place", options.in_place},
          {"untracked", options.untracked},
          {"tracking_noise_m", options.noise.mean_joint_error_m},
          {"noise_seed", options.noise.seed},
          {"studio_seed", options.studio.seed}};
}

CapturePlan PlanCapture(const CaptureOptions& options, const Actor& actor) {
  options.Check();
  CapturePlan result;
  const double fps = options.fps > 0 ? options.fps : (IsRigPresetName(options.rig) ? RigFps(RigPresetFromString(options.rig)) : 45.0);

  // Sequences: every motion in every direction, retargeted, recentred, cut, with tracking noise.
  result.fps = fps;
  std::vector<PlannedSequence>& plan = result.sequences;
  RetargetOptions retarget_options;
  if (!options.joint_map_file.empty()) retarget_options.joint_map = ReadJointMap(options.joint_map_file);
  for (const std::string& spec : ExpandMotionSpecs(options.motions)) {
    const Motion source = LoadSourceMotion(spec, fps);
    const Motion on_actor = RetargetMotion(retarget_options, source, actor);
    for (int d = 0; d < options.directions; ++d) {
      PlannedSequence s;
      s.direction_deg = 360.0 * d / options.directions;
      s.name = fmt::format("{}_dir{:03d}", MotionLabel(spec), static_cast<int>(std::lround(s.direction_deg)));
      s.source = IsBasicMotionName(spec) ? "builtin:" + spec : spec;
      s.truth = SelectCaptureFrames(RotateMotion(on_actor, s.direction_deg), options.frames);
      if (options.in_place) RemoveHorizontalDrift(&s.truth);
      Recentre(&s.truth);
      s.tracked = AddTrackingNoise(options.noise, actor, s.truth, HashName(s.name));
      plan.push_back(std::move(s));
    }
  }
  // Rig: a calibration as it is, or a preset framed to the capture volume the sequences need
  // (the widest horizontal reach of any joint, plus the body's girth).
  std::vector<Camera>& cameras = result.cameras;
  if (IsRigPresetName(options.rig)) {
    double reach = 0;
    for (const PlannedSequence& s : plan) {
      for (const Pose& pose : s.truth.frames) {
        for (const Rigid3d& t : ForwardKinematics(actor.skeleton, pose)) {
          reach = std::max(reach, std::hypot(t.translation().x(), t.translation().z()));
        }
      }
    }
    RigOptions rig_options;
    // Never wider than a 1.5 m radius: beyond that the actor gets too small in the images.
    rig_options.fit_radius_m = std::clamp(reach + 0.15, rig_options.fit_radius_m, 1.5);
    cameras = MakeRig(RigPresetFromString(options.rig), rig_options);
    if (options.width > 0) {
      for (Camera& c : cameras) ScaleCameraImage(options.width, options.height, &c);
    }
  } else {
    cameras = LoadRig(options.rig);
  }
  // Check the rig sees the actor standing in the middle of the studio.
  const AlignedBox3 box = BoundingBox(actor.mesh.positions);
  CheckRigSeesActor(cameras, box, options.rig);
  return result;
}

CaptureSummary CaptureDatabase(const CaptureOptions& options, const Actor& actor, const fs::path& folder) {
  const CapturePlan plan = PlanCapture(options, actor);
  if (options.shard.sharded()) return CaptureShard(options, actor, plan, folder);
  return FilmCapture(options, actor, plan, folder);
}

CaptureSummary FilmCapture(const CaptureOptions& options, const Actor& actor, const CapturePlan& capture_plan,
                           const fs::path& folder) {
  Timer timer;
  CaptureSummary summary;
  const double fps = capture_plan.fps;
  const std::vector<PlannedSequence>& plan = capture_plan.sequences;
  const std::vector<Camera>& cameras = capture_plan.cameras;
  // Database: open to resume (the same actor and storage), or create.
  const std::string actor_glb = ActorGlbBytes(actor);
  const std::string actor_digest = Sha256Hex(actor_glb);
  std::optional<Database> db;
  if (fs::exists(folder / kCatalogFileName)) {
    db.emplace(Database::Open(folder, /*read_only=*/false));
    const std::vector<Camera>& stored = db->Cameras();
    bool same = stored.size() == cameras.size();
    for (size_t i = 0; same && i < cameras.size(); ++i) {
      same = stored[i].name == cameras[i].name && stored[i].width == cameras[i].width &&
             stored[i].height == cameras[i].height;
    }
    if (!same) throw InputError(folder.string(), "", "exists with a different camera rig; choose another folder");
    CheckCanResume(*db, options, actor.name, actor_digest);
    VBC_LOG_INFO("resuming the capture in {}", folder.string());
  } else {
    DatabaseCreateOptions create;
    create.cameras = cameras;
    create.actor_name = actor.name;
    create.skeleton_joint_names = actor.skeleton.joint_names;
    // An untracked capture is what a real studio gives: no poses, no retrieval data (`vbc track`
    // adds them, with the facet count of the actor it tracks with).
    create.tracked = !options.untracked;
    create.num_facets = options.untracked ? 0 : actor.mesh.num_faces();
    create.images = options.images;
    create.provenance = CaptureProvenance(options, fps, cameras);
    db.emplace(Database::Create(folder, create));
  }
  // The tracked template mesh travels with the database: retrieval poses it for the query.
  if (!fs::exists(folder / kDatabaseActorFileName)) WriteBytesAtomically(folder / kDatabaseActorFileName, actor_glb);
  if (db->actor_digest().empty()) db->RecordActorDigest(FileSha256Hex(folder / kDatabaseActorFileName));

  int total = 0;
  for (const PlannedSequence& s : plan) total += s.truth.num_frames();
  summary.frames_total = total;
  summary.sequences = static_cast<int>(plan.size());
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("capture", total, progress_options);
  const StudioRenderer renderer(options.studio, actor);
  std::vector<CameraResponse> responses;
  for (size_t c = 0; c < cameras.size(); ++c) responses.push_back(MakeCameraResponse(options.studio, static_cast<int>(c)));
  WriteMissingPlates(options.studio, actor, cameras, responses, &*db);
  double error_sum = 0;

  for (const PlannedSequence& s : plan) {
    SequenceInfo info;
    info.name = s.name;
    info.motion_source = s.source;
    info.direction_deg = s.direction_deg;
    info.num_frames = s.truth.num_frames();
    info.fps = fps;
    info.provenance = {{"recentred", true}};
    const int sequence_id = db->FindOrAddSequence(info);
    std::vector<int> done = db->CompletedFrames(sequence_id);
    std::vector<bool> have(s.truth.num_frames(), false);
    for (int f : done) {
      if (f >= 0 && f < s.truth.num_frames()) have[f] = true;
    }
    if (!options.untracked) error_sum += MeanCanonicalJointError(actor, s.truth, s.tracked) * s.truth.num_frames();
    for (int f = 0; f < s.truth.num_frames(); ++f) {
      if (have[f]) {
        ++summary.frames_skipped;
        progress.Advance();
        continue;
      }
      const Pose& true_pose = s.truth.frames[f];
      const Pose& tracked_pose = s.tracked.frames[f];
      FrameInput input;
      input.frame = f;
      input.truth = FramePoseOf(actor, true_pose);
      if (!options.untracked) input.tracked = FramePoseOf(actor, tracked_pose);
      input.views.resize(cameras.size());
      Timer render_timer;
      // Views in parallel; each view is deterministic on its own (noise keyed by sequence, frame, camera).
      ParallelFor(static_cast<int64_t>(cameras.size()), [&](int64_t c) {
        const uint64_t key = HashName(s.name) ^ (static_cast<uint64_t>(f) * 0x9E3779B97F4A7C15ull) ^ (static_cast<uint64_t>(c) << 48);
        StudioView view = renderer.Render(true_pose, cameras[c], responses[c], key);
        FrameViewInput& v = input.views[c];
        v.image = std::move(view.image);
        v.mask = std::move(view.mask);
      });
      if (!options.untracked) {
        // Registration and the facets visible of the tracked mesh (what retrieval can know).
        std::vector<RetrievalView> retrieval = ComputeRetrievalViews(actor, cameras, tracked_pose);
        for (size_t c = 0; c < cameras.size(); ++c) {
          input.views[c].registered = retrieval[c].registered;
          input.views[c].visible_facets = std::move(retrieval[c].visible_facets);
        }
      }
      summary.render_seconds += render_timer.ElapsedSeconds();
      db->WriteFrame(sequence_id, input);
      ++summary.frames_written;
      summary.images_written += static_cast<int64_t>(cameras.size());
      progress.Advance();
    }
    db->MarkSequenceComplete(sequence_id);
  }
  progress.Finish();
  summary.seconds = timer.ElapsedSeconds();
  summary.images_per_second = summary.seconds > 0 ? summary.images_written / summary.seconds : 0;
  summary.mean_tracking_error_m = total > 0 ? error_sum / total : 0;
  return summary;
}

}  // namespace vbc
