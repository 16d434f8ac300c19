// `vbc db segment`'s steps (segment_run.h).
#include "vbc/pipeline/segment_run.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/photo.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/plate_files.h"
#include "vbc/pipeline/main_light.h"
#include "vbc/pipeline/shadow_light.h"
#include "vbc/pipeline/silhouette.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

std::vector<SequenceInfo> ChosenSequences(const Database& db, const std::vector<std::string>& wanted) {
  const std::vector<SequenceInfo> all = db.Sequences();
  if (all.empty()) throw InputError(db.folder().string(), "", "database has no sequences");
  if (wanted.empty()) return all;
  std::vector<SequenceInfo> chosen;
  std::vector<std::string> names;
  for (const SequenceInfo& s : all) names.push_back(s.name);
  for (const std::string& name : wanted) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      throw InputError(db.folder().string(), "", fmt::format("--sequences: no sequence '{}' (the database has: {})", name, fmt::join(names, ", ")));
    chosen.push_back(all[it - names.begin()]);
  }
  return chosen;
}

// Plates per camera: given (and stored), stored, or the temporal median over `sequences` (the
// people left out when `regions` has every sequence's keypoints; `unknown` then gets, per camera,
// where the plate could not see past them).
std::vector<cv::Mat> Plates(const SegmentDatabaseOptions& options, const std::vector<SequenceInfo>& sequences,
                            const std::map<int, KeypointRegions>& regions, Database* db, std::string* source,
                            std::vector<cv::Mat>* unknown) {
  const int num_cameras = db->NumCameras();
  std::vector<cv::Mat> plates(num_cameras);
  if (!options.background.empty()) {
    plates = ReadPlateFolder(options.background, db->Cameras());
    for (int c = 0; c < num_cameras; ++c) db->WritePlate(c, plates[c]);
    *source = "given";
    return plates;
  }
  bool all_stored = true;
  for (int c = 0; c < num_cameras; ++c) {
    plates[c] = db->ReadPlate(c);
    all_stored = all_stored && !plates[c].empty();
  }
  if (all_stored) {
    *source = "stored";
    return plates;
  }
  // The temporal median, over frames spread across the sequences.
  std::vector<std::pair<int, int>> frames;  // (sequence id, frame)
  for (const SequenceInfo& s : sequences)
    for (int f : db->CompletedFrames(s.id)) frames.emplace_back(s.id, f);
  if (frames.size() < 3)
    throw InputError(db->folder().string(), "", fmt::format("{} frame(s) are too few for a median plate: give clean plates (--background)", frames.size()));
  const std::vector<int> picks = SpreadFrames(static_cast<int>(frames.size()), options.median_frames);
  // With the people's keypoints, each frame's median sample is taken only outside them.
  const bool exclude = regions.size() == sequences.size();
  VBC_LOG_INFO("no background plates: the median of {} frames per camera stands in{}", picks.size(),
               exclude ? ", each frame's people (from the keypoints the database keeps) left out" : "");
  const int min_free = std::max(3, static_cast<int>(picks.size()) / 8);
  unknown->assign(num_cameras, cv::Mat());
  for (int c = 0; c < num_cameras; ++c) {
    std::vector<cv::Mat> images(picks.size()), excluded(exclude ? picks.size() : 0);
    ParallelFor(static_cast<int64_t>(picks.size()), [&](int64_t i) {
      const auto& [sequence, frame] = frames[picks[i]];
      images[i] = db->ReadImage(sequence, frame, c);
      if (exclude) excluded[i] = regions.at(sequence).People(frame, c);
    });
    if (!exclude) {
      plates[c] = MedianPlate(images);
      continue;
    }
    cv::Mat& fallback = (*unknown)[c];
    plates[c] = MedianPlateExcluding(images, excluded, min_free, &fallback);
    // Where the people always were, the plain median is one of them: the background is guessed
    // from around instead (a wall, a floor, a mat are mostly smooth).
    if (cv::countNonZero(fallback) > 0) cv::inpaint(plates[c], fallback, plates[c], 5, cv::INPAINT_TELEA);
    VBC_LOG_INFO("camera {}: {:.2f}% of the plate behind the people in all but {} of {} frames (filled in from around)",
                 db->Cameras()[c].name, 100.0 * cv::countNonZero(fallback) / fallback.total(), min_free - 1, picks.size());
  }
  *source = exclude ? "median-keypoints" : "median";
  return plates;
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const int united = cv::countNonZero(a | b);
  return united > 0 ? static_cast<double>(cv::countNonZero(a & b)) / united : 1.0;
}

// The shape prior: the tracked mesh, when the database has tracked poses for every frame (auto) or
// when asked (on); its actor then.
void ChoosePrior(const SegmentDatabaseOptions& options, const Database& db, SegmentRun* run) {
  const std::string folder = db.folder().string();
  bool all_tracked = true;
  for (const SequenceInfo& s : run->sequences)
    all_tracked = all_tracked && db.LoadFramePose(s.id, 0, PoseKind::kTracked).has_value();
  run->use_prior = options.prior == PriorMode::kOn || (options.prior == PriorMode::kAuto && all_tracked);
  if (run->use_prior && !all_tracked)
    throw InputError(folder, "--prior on", "not every sequence has tracked poses: run vbc track first");
  if (!run->use_prior) return;
  const fs::path actor_path = options.actor_file.empty() ? db.folder() / kDatabaseActorFileName : options.actor_file;
  if (!fs::exists(actor_path))
    throw InputError(folder, "", "has no actor.glb for the shape prior: give the tracked actor (--actor) or --prior off");
  run->actor.emplace(LoadActor(actor_path));
  if (run->actor->skeleton.joint_names != db.skeleton_joint_names())
    throw InputError(actor_path.string(), "", fmt::format("its skeleton ({} joints) is not the one the database is tracked with ({} joints)",
                                                          run->actor->skeleton.joint_names.size(), db.skeleton_joint_names().size()));
}

}  // namespace

SegmentRun PrepareSegmentRun(const SegmentDatabaseOptions& options, Database* db) {
  SegmentRun run;
  run.sequences = ChosenSequences(*db, options.sequences);
  for (const SequenceInfo& s : run.sequences) {
    if (db->FrameCount(s.id) != s.num_frames)
      throw InputError(db->folder().string(), fmt::format("sequence '{}'", s.name),
                       fmt::format("incomplete ({} of {} frames stored): finish its capture or import first", db->FrameCount(s.id), s.num_frames));
  }
  ChoosePrior(options, *db, &run);
  run.keypoints_prior = options.prior == PriorMode::kAuto;

  // The keypoints the database keeps (sequence id -> them): the people left out of a median
  // plate, and the actor's region as prior before any tracking.
  if (options.prior != PriorMode::kOff || (options.background.empty() && db->ReadPlate(0).empty())) {
    for (const SequenceInfo& s : run.sequences)
      if (std::optional<KeypointRegions> r = KeypointRegions::Load(*db, s)) run.regions.emplace(s.id, std::move(*r));
  }
  run.unknown_plate.assign(db->NumCameras(), cv::Mat());
  run.plates = Plates(options, run.sequences, run.regions, db, &run.plates_source, &run.unknown_plate);
  run.segmentation = options.segmentation;
  // A median plate keeps the actor's shadow where he stood longest.
  if (run.plates_source != "given" && run.plates_source != "stored") run.segmentation.subtraction.suppress_highlights = true;
  return run;
}

SequenceSegmentSummary SegmentSequence(const SegmentRun& run, const SequenceInfo& s, const Database& previous,
                                       Database* db, ProgressBar* progress) {
  Timer timer;
  const std::vector<Camera>& cameras = db->Cameras();
  const int num_cameras = db->NumCameras();
  SequenceSegmentSummary q;
  q.name = s.name;
  q.frames = s.num_frames;
  const KeypointRegions* keypoints = nullptr;
  if (!run.use_prior && run.keypoints_prior && run.regions.count(s.id)) keypoints = &run.regions.at(s.id);
  q.used_prior = run.use_prior || keypoints != nullptr;
  q.prior = run.use_prior ? "mesh" : keypoints != nullptr ? "keypoints" : "none";

  // Per view (frame-major) its statistics, summed in order afterwards: the same sums in any process.
  const size_t views = static_cast<size_t>(s.num_frames) * num_cameras;
  std::vector<double> foreground(views), noise(views), change(views);
  std::vector<uint8_t> has_actor(views);
  std::vector<std::optional<ShadowLightVote>> votes(s.num_frames);
  ParallelFor(s.num_frames, [&](int64_t frame) {
    const int f = static_cast<int>(frame);
    std::optional<FramePose> pose;
    std::vector<Vec3f> vertices;
    if (run.use_prior) {
      pose = db->LoadFramePose(s.id, f, PoseKind::kTracked);
      vertices = PosedVertices(*run.actor, pose->pose);
    }
    std::vector<cv::Mat> shadows(num_cameras);
    for (int c = 0; c < num_cameras; ++c) {
      const cv::Mat image = db->ReadImage(s.id, f, c);
      ViewSegmentation view;
      if (pose) {
        ShapePrior prior = MeshShapePrior(run.segmentation.prior, RenderSilhouette(*run.actor, cameras[c], vertices));
        prior.unknown_plate = run.unknown_plate[c];
        view = SegmentView(run.segmentation, image, run.plates[c], &prior);
      } else {
        const std::optional<ShapePrior> prior = keypoints ? keypoints->ActorPrior(f, c, run.unknown_plate[c]) : std::nullopt;
        view = SegmentView(run.segmentation, image, run.plates[c], prior ? &*prior : nullptr);
      }
      shadows[c] = std::move(view.shadow);
      const cv::Mat old = previous.ReadMask(s.id, f, c);
      db->WriteMask(s.id, f, c, view.mask);
      const int pixels = cv::countNonZero(view.mask);
      const size_t v = static_cast<size_t>(f) * num_cameras + c;
      foreground[v] = static_cast<double>(pixels) / view.mask.total();
      noise[v] = view.noise_sigma;
      change[v] = Iou(old, view.mask);
      has_actor[v] = pixels > 0;
    }
    if (run.use_prior) votes[f] = VoteForShadowLight(ShadowLightOptions{}, vertices, cameras, shadows);
    progress->Advance();
  });

  // The sequence's summary and record.
  double foreground_sum = 0, noise_sum = 0, change_sum = 0;
  for (size_t v = 0; v < views; ++v) {
    foreground_sum += foreground[v];
    noise_sum += noise[v];
    change_sum += change[v];
  }
  q.mean_foreground = foreground_sum / static_cast<double>(views);
  q.mean_noise_sigma = noise_sum / static_cast<double>(views);
  q.mean_change_iou = change_sum / static_cast<double>(views);
  for (int c = 0; c < num_cameras; ++c) {
    bool seen = false;
    for (int f = 0; f < s.num_frames; ++f) seen = seen || has_actor[static_cast<size_t>(f) * num_cameras + c];
    if (!seen) q.cameras_without_actor.push_back(cameras[c].name);
  }
  q.seconds = timer.ElapsedSeconds();
  Json record = {{"plates", run.plates_source}, {"summary", q.ToJson()}};
  if (run.use_prior) {
    std::vector<ShadowLightVote> kept;
    for (const std::optional<ShadowLightVote>& v : votes)
      if (v) kept.push_back(*v);
    record[kShadowVotesKey] = ShadowLightVotesToJson(kept);
  }
  db->WriteSegmentation(s.id, record);
  return q;
}

}  // namespace vbc
