#include "vbc/pipeline/segment_database.h"

#include <algorithm>
#include <map>
#include <atomic>
#include <mutex>
#include <optional>

#include <fmt/format.h>
#include <opencv2/photo.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/plate_files.h"
#include "vbc/pipeline/keypoint_regions.h"
#include "vbc/pipeline/shadow_light.h"
#include "vbc/pipeline/silhouette.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

const char* PriorModeName(PriorMode mode) {
  switch (mode) {
    case PriorMode::kAuto: return "auto";
    case PriorMode::kOn: return "on";
    case PriorMode::kOff: return "off";
  }
  return "?";
}

PriorMode PriorModeFromName(const std::string& name) {
  for (PriorMode m : {PriorMode::kAuto, PriorMode::kOn, PriorMode::kOff})
    if (name == PriorModeName(m)) return m;
  throw InputError("", "--prior", fmt::format("'{}' is not one of auto, on, off", name));
}

void SegmentDatabaseOptions::Check() const {
  if (median_frames < 3) VBC_THROW_INPUT("--median-frames {} must be >= 3", median_frames);
  segmentation.Check();
}

nlohmann::json SequenceSegmentSummary::ToJson() const {
  return {{"name", name},
          {"frames", frames},
          {"used_prior", used_prior},
          {"prior", prior},
          {"mean_foreground", mean_foreground},
          {"mean_noise_sigma", mean_noise_sigma},
          {"mean_change_iou", mean_change_iou},
          {"cameras_without_actor", cameras_without_actor},
          {"seconds", seconds}};
}

std::string SegmentDatabaseSummary::ToText() const {
  std::string s = fmt::format("plates: {}\n", plates);
  for (const SequenceSegmentSummary& q : sequences) {
    s += fmt::format("  {:<28} {:>4} frames  prior {:<9}  foreground {:5.2f}%  noise {:.1f}  IoU with the old masks {:.3f}\n",
                     q.name, q.frames, q.prior, 100 * q.mean_foreground, q.mean_noise_sigma,
                     q.mean_change_iou);
    if (!q.cameras_without_actor.empty())
      s += fmt::format("    no actor found in camera(s) {}\n", fmt::join(q.cameras_without_actor, ", "));
  }
  if (main_light.contains("direction")) {
    const std::vector<double> d = main_light["direction"].get<std::vector<double>>();
    s += fmt::format("main light (from the actor's shadows): toward ({:.3f}, {:.3f}, {:.3f}), {} time steps, spread {:.1f} deg\n",
                     d[0], d[1], d[2], main_light["time_steps"].get<int>(), main_light["spread_deg"].get<double>());
  }
  s += fmt::format("segmented {} sequence(s) in {:.1f} s\n", sequences.size(), seconds);
  return s;
}

nlohmann::json SegmentDatabaseSummary::ToJson() const {
  nlohmann::json seqs = nlohmann::json::array();
  for (const SequenceSegmentSummary& q : sequences) seqs.push_back(q.ToJson());
  return {{"plates", plates}, {"sequences", seqs}, {"main_light", main_light}, {"seconds", seconds}};
}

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

}  // namespace

SegmentDatabaseSummary SegmentDatabase(const SegmentDatabaseOptions& options, const fs::path& folder) {
  options.Check();
  Timer timer;
  SegmentDatabaseSummary summary;
  Database db = Database::Open(folder, /*read_only=*/false);
  const std::vector<SequenceInfo> sequences = ChosenSequences(db, options.sequences);
  for (const SequenceInfo& s : sequences) {
    if (db.FrameCount(s.id) != s.num_frames)
      throw InputError(folder.string(), fmt::format("sequence '{}'", s.name),
                       fmt::format("incomplete ({} of {} frames stored): finish its capture or import first", db.FrameCount(s.id), s.num_frames));
  }

  // The shape prior: the tracked mesh, when the database has tracked poses for every frame.
  bool all_tracked = true;
  for (const SequenceInfo& s : sequences)
    all_tracked = all_tracked && db.LoadFramePose(s.id, 0, PoseKind::kTracked).has_value();
  const bool use_prior = options.prior == PriorMode::kOn || (options.prior == PriorMode::kAuto && all_tracked);
  if (use_prior && !all_tracked)
    throw InputError(folder.string(), "--prior on", "not every sequence has tracked poses: run vbc track first");
  std::optional<Actor> actor;
  if (use_prior) {
    const fs::path actor_path = options.actor_file.empty() ? folder / kDatabaseActorFileName : options.actor_file;
    if (!fs::exists(actor_path))
      throw InputError(folder.string(), "", "has no actor.glb for the shape prior: give the tracked actor (--actor) or --prior off");
    actor.emplace(LoadActor(actor_path));
    if (actor->skeleton.joint_names != db.skeleton_joint_names())
      throw InputError(actor_path.string(), "", fmt::format("its skeleton ({} joints) is not the one the database is tracked with ({} joints)",
                                                            actor->skeleton.joint_names.size(), db.skeleton_joint_names().size()));
  }

  // The keypoints the database keeps (sequence id -> them): the people left out of a median
  // plate, and the actor's region as prior before any tracking.
  std::map<int, KeypointRegions> regions;
  if (options.prior != PriorMode::kOff || (options.background.empty() && db.ReadPlate(0).empty())) {
    for (const SequenceInfo& s : sequences)
      if (std::optional<KeypointRegions> r = KeypointRegions::Load(db, s)) regions.emplace(s.id, std::move(*r));
  }
  std::vector<cv::Mat> unknown_plate(db.NumCameras());
  const std::vector<cv::Mat> plates = Plates(options, sequences, regions, &db, &summary.plates, &unknown_plate);
  SegmentationOptions segmentation = options.segmentation;
  // A median plate keeps the actor's shadow where he stood longest.
  if (summary.plates != "given" && summary.plates != "stored") segmentation.subtraction.suppress_highlights = true;
  const std::vector<Camera>& cameras = db.Cameras();
  const int num_cameras = db.NumCameras();
  int64_t total = 0;
  for (const SequenceInfo& s : sequences) total += s.num_frames;
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("segment", total, progress_options);

  ShadowLightEstimator light;  // the main light, from the shadows the tracked actor casts
  for (const SequenceInfo& s : sequences) {
    Timer sequence_timer;
    SequenceSegmentSummary q;
    q.name = s.name;
    q.frames = s.num_frames;
    const KeypointRegions* keypoints = nullptr;
    if (!use_prior && options.prior == PriorMode::kAuto && regions.count(s.id)) keypoints = &regions.at(s.id);
    q.used_prior = use_prior || keypoints != nullptr;
    q.prior = use_prior ? "mesh" : keypoints != nullptr ? "keypoints" : "none";
    std::mutex mutex;
    double foreground = 0, noise = 0, change = 0;
    std::vector<int> frames_with_actor(num_cameras, 0);
    ParallelFor(s.num_frames, [&](int64_t frame) {
      const int f = static_cast<int>(frame);
      std::optional<FramePose> pose;
      std::vector<Vec3f> vertices;
      if (use_prior) {
        pose = db.LoadFramePose(s.id, f, PoseKind::kTracked);
        vertices = PosedVertices(*actor, pose->pose);
      }
      std::vector<cv::Mat> shadows(num_cameras);
      for (int c = 0; c < num_cameras; ++c) {
        const cv::Mat image = db.ReadImage(s.id, f, c);
        ViewSegmentation view;
        if (pose) {
          ShapePrior prior = MeshShapePrior(segmentation.prior, RenderSilhouette(*actor, cameras[c], vertices));
          prior.unknown_plate = unknown_plate[c];
          view = SegmentView(segmentation, image, plates[c], &prior);
        } else {
          const std::optional<ShapePrior> prior = keypoints ? keypoints->ActorPrior(f, c, unknown_plate[c]) : std::nullopt;
          view = SegmentView(segmentation, image, plates[c], prior ? &*prior : nullptr);
        }
        shadows[c] = std::move(view.shadow);
        const cv::Mat old = db.ReadMask(s.id, f, c);
        db.WriteMask(s.id, f, c, view.mask);
        const int pixels = cv::countNonZero(view.mask);
        std::lock_guard lock(mutex);
        foreground += static_cast<double>(pixels) / view.mask.total();
        noise += view.noise_sigma;
        change += Iou(old, view.mask);
        if (pixels > 0) ++frames_with_actor[c];
      }
      if (use_prior) light.Add(vertices, cameras, shadows);
      progress.Advance();
    });
    const double views = static_cast<double>(s.num_frames) * num_cameras;
    q.mean_foreground = foreground / views;
    q.mean_noise_sigma = noise / views;
    q.mean_change_iou = change / views;
    for (int c = 0; c < num_cameras; ++c)
      if (frames_with_actor[c] == 0) q.cameras_without_actor.push_back(cameras[c].name);
    q.seconds = sequence_timer.ElapsedSeconds();
    db.WriteSegmentation(s.id, {{"plates", summary.plates}, {"summary", q.ToJson()}});
    summary.sequences.push_back(std::move(q));
  }
  progress.Finish();
  if (use_prior) {
    Json estimate;
    light.Estimate(&estimate);
    summary.main_light = estimate;
    for (const SequenceInfo& s : sequences) {
      for (auto& [id, record] : db.Segmentations()) {
        if (id != s.id) continue;
        record["main_light"] = estimate;
        db.WriteSegmentation(id, record);
      }
    }
  }
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

}  // namespace vbc
