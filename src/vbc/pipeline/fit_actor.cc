#include "vbc/pipeline/fit_actor.h"

#include <algorithm>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/pipeline/track_inputs.h"
#include "vbc/tracking/initialization.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void FitActorOptions::Check() const {
  fit.Check();
  if (frames < 1) VBC_THROW_INPUT("--frames {}: must be >= 1", frames);
  if (!keypoints_dir.empty() && !fs::is_directory(keypoints_dir))
    VBC_THROW_INPUT("--keypoints {}: no such folder", keypoints_dir.string());
}

std::string FitActorSummary::ToText() const {
  std::string s = fmt::format("fitted {} to {} time step(s) ({}){}:\n", template_name, frames.size(), fmt::join(frames, ", "),
                              from_keypoints ? ", limbs started from the keypoints" : "");
  std::string lengths, girths;
  for (int k = 0; k < ActorShape::kNumParameters; ++k) {
    std::string& line = k < kNumLengthGroups ? lengths : girths;
    const std::string name = ActorShape::ParameterName(k);
    line += fmt::format(" {} {:.3f}", name.substr(name.find('.') + 1), shape.scales[k]);
  }
  s += "  length:" + lengths + "\n  girth: " + girths + "\n";
  if (!height_factors.empty()) {
    s += "  height search (mean 1 - IoU):";
    for (size_t i = 0; i < height_factors.size() && i < height_mismatch.size(); ++i)
      s += fmt::format(" x{:.2f} {:.4f}", height_factors[i], height_mismatch[i]);
    s += fmt::format("; kept x{:.2f}\n", height_factor);
  }
  s += fmt::format("  silhouette IoU {:.3f} (template) -> {:.3f} (fitted); {} shape evaluations; {:.1f} s\n", iou_before,
                   iou_after, evaluations, seconds);
  return s;
}

nlohmann::json FitActorSummary::ToJson() const {
  return {{"template", template_name}, {"frames", frames},           {"from_keypoints", from_keypoints},
          {"initial", initial.ToJson()}, {"shape", shape.ToJson()},    {"iou_before", iou_before},
          {"iou_after", iou_after},      {"iou_per_round", iou_per_round}, {"evaluations", evaluations},
          {"seconds", seconds},
          {"height_search", {{"factors", height_factors}, {"mismatch", height_mismatch}, {"kept", height_factor}}}};
}

namespace {

struct ChosenFrames {
  std::vector<std::string> names;  // "sequence:frame"
  std::vector<int> frames;         // frame numbers (for the keypoints)
  std::vector<FrameObservation> observations;
};

// `count` time steps spread evenly over the sequences' frames; a time step fewer than
// `min_cameras` cameras see is passed over for the next one.
ChosenFrames ChooseFrames(const FitActorOptions& options, const Database& db) {
  const std::string folder = db.folder().string();
  std::vector<SequenceInfo> sequences = db.Sequences();
  std::vector<std::string> names;
  for (const SequenceInfo& s : sequences) names.push_back(s.name);
  for (const std::string& wanted : options.sequences) {
    if (std::find(names.begin(), names.end(), wanted) == names.end())
      throw InputError(folder, "", fmt::format("--sequences: no sequence '{}' (the database has: {})", wanted, fmt::join(names, ", ")));
  }
  std::vector<std::pair<const SequenceInfo*, int>> candidates;
  for (const SequenceInfo& s : sequences) {
    if (!options.sequences.empty() && std::find(options.sequences.begin(), options.sequences.end(), s.name) == options.sequences.end()) continue;
    for (int f : db.CompletedFrames(s.id)) candidates.emplace_back(&s, f);
  }
  if (candidates.empty()) throw InputError(folder, "", "has no stored frames to fit the actor to");

  ChosenFrames chosen;
  const int wanted = std::min<int>(options.frames, candidates.size());
  const int min_cameras = options.fit.tracker.min_cameras;
  TrackerOptions read_options = options.fit.tracker;
  read_options.flow_points_per_camera = 0;  // the fit follows no optical flow: no grey images
  // Time steps read at most while looking for ones that show the actor.
  const int max_reads = std::max(30, 10 * wanted);
  int masks_read = 0, unsegmented = 0, read = 0;
  size_t next = 0;
  for (int i = 0; i < wanted && next < candidates.size() && read < max_reads; ++i) {
    next = std::max(next, static_cast<size_t>((i + 0.5) * candidates.size() / wanted));
    for (; next < candidates.size() && read < max_reads; ++next) {
      const auto& [sequence, frame] = candidates[next];
      int full = 0;
      FrameObservation observation = ReadTrackObservation(db, sequence->id, frame, read_options, &full);
      ++read;
      masks_read += db.NumCameras();
      unsegmented += full;
      if (observation.CamerasSeeing() < min_cameras) continue;
      chosen.names.push_back(fmt::format("{}:{}", sequence->name, frame));
      chosen.frames.push_back(frame);
      chosen.observations.push_back(std::move(observation));
      ++next;
      break;
    }
  }
  if (chosen.observations.empty()) {
    if (unsegmented == masks_read)
      throw InputError(folder, "", fmt::format("has no masks: all {} masks read cover the whole image (an unsegmented capture?); "
                                               "segment the capture first", masks_read));
    throw InputError(folder, "", fmt::format("no camera sees the actor: in none of the {} time steps read do {} or more cameras' "
                                             "masks show it (masks empty or covering the whole image)", read, min_cameras));
  }
  if (static_cast<int>(chosen.observations.size()) < wanted)
    VBC_LOG_WARN("{}: only {} of {} time steps show the actor in {} or more cameras", folder, chosen.observations.size(), wanted, min_cameras);
  return chosen;
}

}  // namespace

FitActorSummary FitActor(const FitActorOptions& options, const Actor& template_actor, const std::string& source,
                         const fs::path& folder, Actor* fitted) {
  options.Check();
  Timer timer;
  FitActorSummary summary;
  summary.template_name = template_actor.name;
  const ActorShaper shaper(template_actor, source);
  const Database db = Database::Open(folder, /*read_only=*/true);
  const std::vector<Camera> cameras = TrackingCameras(db.Cameras(), options.fit.tracker.image_scale);
  if (cameras.front().width != db.Cameras().front().width)
    VBC_LOG_INFO("fitting at {:.3f} of the images' size ({}x{})", ResolvedImageScale(db.Cameras(), options.fit.tracker.image_scale),
                 cameras.front().width, cameras.front().height);
  ChosenFrames chosen = ChooseFrames(options, db);
  summary.frames = chosen.names;

  // The user's keypoints: onto the time steps, and the limbs' lengths from their triangulation.
  ActorShape initial;
  // Kept in the database (vbc db import --keypoints) for the one sequence fitted to.
  const std::vector<SequenceInfo> sequences = db.Sequences();
  const std::string only = options.sequences.size() == 1 ? options.sequences[0]
                           : options.sequences.empty() && sequences.size() == 1 ? sequences[0].name : "";
  const bool stored = options.keypoints_dir.empty() && !StoredKeypoints(folder, only).empty();
  if (!options.keypoints_dir.empty() || stored) {
    TrackDatabaseOptions track;
    track.keypoints_dir = options.keypoints_dir;
    track.keypoint_model = options.keypoint_model;
    track.sequences = options.sequences;
    track.tracker.image_scale = options.fit.tracker.image_scale;
    const TrackInputs inputs = LoadTrackInputs(track, template_actor, db);
    const FrameTracker tracker(options.fit.tracker, template_actor, cameras);
    std::vector<std::vector<std::pair<int, Vec3d>>> joints;
    for (size_t i = 0; i < chosen.observations.size(); ++i) {
      inputs.AddTo(tracker, chosen.frames[i], &chosen.observations[i]);
      joints.push_back(TriangulateKeypoints(chosen.observations[i], cameras, options.fit.tracker.min_keypoint_confidence));
    }
    initial = ShapeFromJoints(template_actor, joints);
    summary.from_keypoints = true;
  }
  summary.initial = initial;

  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("actor fit", ActorFitProgressSteps(options.fit, chosen.observations.size()), progress_options);
  const ActorFitResult result = FitActorShape(options.fit, shaper, cameras, chosen.observations, initial, [&] { progress.Advance(); });
  progress.Finish();

  summary.shape = result.shape;
  summary.iou_before = result.iou_before;
  summary.iou_after = result.iou_after;
  summary.iou_per_round = result.iou_per_round;
  summary.evaluations = result.evaluations;
  summary.height_factor = result.height_factor;
  summary.height_factors = options.fit.height_factors;
  summary.height_mismatch = result.height_mismatch;
  *fitted = shaper.Shaped(result.shape);
  fitted->metadata["actor_fit"]["database"] = fs::absolute(folder).string();
  fitted->metadata["actor_fit"]["frames"] = summary.frames;
  fitted->metadata["actor_fit"]["iou_before"] = summary.iou_before;
  fitted->metadata["actor_fit"]["iou_after"] = summary.iou_after;
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

FitActorSummary FitActorToDatabase(const FitActorOptions& options, const fs::path& folder) {
  options.Check();
  if (options.output.empty()) VBC_THROW_INPUT("actor fit: no output file (-o)");
  if (!fs::is_regular_file(options.actor_file)) VBC_THROW_INPUT("--actor {}: no such file", options.actor_file.string());
  const Actor template_actor = LoadActor(options.actor_file);
  Actor fitted;
  FitActorSummary summary = FitActor(options, template_actor, options.actor_file.string(), folder, &fitted);
  SaveActorGlb(fitted, options.output);
  VBC_LOG_INFO("wrote {}", options.output.string());
  return summary;
}

}  // namespace vbc
