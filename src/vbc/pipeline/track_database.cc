#include "vbc/pipeline/track_database.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <set>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/database/retrieval_views.h"
#include "vbc/pipeline/track_inputs.h"
#include "vbc/tracking/sequence_tracker.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void TrackDatabaseOptions::Check() const {
  tracker.Check();
  if (!actor_file.empty() && !fs::is_regular_file(actor_file))
    VBC_THROW_INPUT("--actor {}: no such file", actor_file.string());
  if (!keypoints_dir.empty() && !fs::is_directory(keypoints_dir))
    VBC_THROW_INPUT("--keypoints {}: no such folder", keypoints_dir.string());
  if (!markers_file.empty() && !fs::exists(markers_file))
    VBC_THROW_INPUT("--markers {}: no such file or folder", markers_file.string());
  if (markers_only && markers_file.empty()) VBC_THROW_INPUT("--markers-only: no --markers given");
}

nlohmann::json SequenceTrackSummary::ToJson() const {
  return {{"name", name},
          {"frames", frames},
          {"limbs_searched", limbs_searched},
          {"reinitialized", reinitialized},
          {"revised", revised},
          {"unobserved", unobserved},
          {"unobserved_frames", unobserved_frames},
          {"mean_confidence", mean_confidence},
          {"min_confidence", min_confidence},
          {"seconds_per_frame", seconds_per_frame},
          {"mean_flow_targets", mean_flow_targets},
          {"cameras_never_seeing", cameras_never_seeing}};
}

std::string TrackDatabaseSummary::ToText() const {
  std::string s;
  for (const SequenceTrackSummary& q : sequences) {
    s += fmt::format("  {}: {} frames, silhouette IoU mean {:.3f} (min {:.3f}), {} with limbs searched, {} re-initialized, {} revised by the backward pass, {} unobserved, {:.2f} s/frame\n",
                     q.name, q.frames, q.mean_confidence, q.min_confidence, q.limbs_searched, q.reinitialized, q.revised, q.unobserved, q.seconds_per_frame);
    if (!q.cameras_never_seeing.empty())
      s += fmt::format("    cameras that never see the actor (left out): {}\n", fmt::join(q.cameras_never_seeing, ", "));
    if (!q.unobserved_frames.empty()) {
      std::string list;
      for (size_t i = 0; i < q.unobserved_frames.size() && i < 20; ++i) list += (i ? ", " : "") + std::to_string(q.unobserved_frames[i]);
      s += fmt::format("    not tracked (too few cameras see the actor): frames {}{}\n", list, q.unobserved_frames.size() > 20 ? ", ..." : "");
    }
  }
  if (!skipped.empty()) s += fmt::format("  {} sequence(s) already tracked, skipped\n", skipped.size());
  s += fmt::format("tracked {} sequence(s) in {:.1f} s; the database is {}\n", sequences.size(), seconds,
                   database_tracked ? "tracked" : "not yet tracked in full");
  return s;
}

nlohmann::json TrackDatabaseSummary::ToJson() const {
  nlohmann::json seqs = nlohmann::json::array();
  for (const SequenceTrackSummary& q : sequences) seqs.push_back(q.ToJson());
  return {{"sequences", seqs}, {"skipped", skipped}, {"database_tracked", database_tracked}, {"seconds", seconds}};
}

TrackDatabaseSummary TrackDatabase(const TrackDatabaseOptions& options, const fs::path& folder) {
  options.Check();
  if (options.shard.sharded()) return TrackShard(options, folder);
  Timer timer;
  TrackDatabaseSummary summary;
  Database db = Database::Open(folder, /*read_only=*/false);
  const fs::path actor_path = options.actor_file.empty() ? folder / kDatabaseActorFileName : options.actor_file;
  if (!fs::exists(actor_path))
    throw InputError(folder.string(), "", "has no actor.glb: give the actor to track with (--actor)");
  const Actor actor = LoadActor(actor_path);
  const std::vector<Camera>& cameras = db.Cameras();

  // What to track, and what the database already has.
  const std::vector<SequenceInfo> all = db.Sequences();
  if (all.empty()) throw InputError(folder.string(), "", "database has no sequences");
  std::vector<std::string> names;
  std::vector<int> chosen;  // the ids --sequences names
  for (const SequenceInfo& s : all) names.push_back(s.name);
  for (const std::string& wanted : options.sequences) {
    const auto it = std::find(names.begin(), names.end(), wanted);
    if (it == names.end())
      throw InputError(folder.string(), "", fmt::format("--sequences: no sequence '{}' (the database has: {})", wanted, fmt::join(names, ", ")));
    chosen.push_back(all[it - names.begin()].id);
  }
  std::set<int> done;
  for (const auto& [id, s] : db.TrackedSequences()) done.insert(id);
  const bool from_capture = db.tracked() && done.empty();  // poses a capture stored, not a tracking
  // What --replace clears; cleared only once the inputs have been read, so that a bad input
  // loses nothing.
  std::optional<std::vector<int>> to_clear;  // empty = all
  if (db.tracked() || !done.empty()) {
    if (options.replace && chosen.empty()) {
      to_clear.emplace();
      done.clear();
    } else if (options.replace && from_capture) {
      throw InputError(folder.string(), "", "its tracked poses come from its capture: --replace replaces them all (without --sequences)");
    } else if (options.replace) {
      // Only the sequences asked for; the others keep their tracked poses, so they must share
      // the tracking actor (checked before anything is cleared).
      const bool others_stay = std::any_of(done.begin(), done.end(), [&](int id) {
        return std::find(chosen.begin(), chosen.end(), id) == chosen.end();
      });
      if (others_stay && (actor.skeleton.joint_names != db.skeleton_joint_names() || actor.mesh.num_faces() != db.num_facets()))
        throw InputError(folder.string(), "", fmt::format(
            "--replace --sequences: the other sequences are tracked with another actor ({} joints, {} facets; {} has {} "
            "joints, {} facets): replace them all (--replace without --sequences)",
            db.skeleton_joint_names().size(), db.num_facets(), actor_path.string(), actor.skeleton.joint_names.size(),
            actor.mesh.num_faces()));
      to_clear = chosen;
      for (int id : chosen) done.erase(id);
    } else if (from_capture) {
      throw InputError(folder.string(), "", "already has tracked poses (from its capture); --replace replaces them");
    }
  }
  std::vector<SequenceInfo> todo;
  for (const SequenceInfo& s : all) {
    if (!options.sequences.empty() && std::find(options.sequences.begin(), options.sequences.end(), s.name) == options.sequences.end()) continue;
    if (done.count(s.id)) {
      summary.skipped.push_back(s.name);
      continue;
    }
    if (!s.complete || db.FrameCount(s.id) != s.num_frames)
      throw InputError(folder.string(), fmt::format("sequence '{}'", s.name),
                       fmt::format("incomplete ({} of {} frames stored): finish its capture or import first", db.FrameCount(s.id), s.num_frames));
    todo.push_back(s);
  }
  if (todo.empty() && !summary.skipped.empty() && db.tracked()) {
    summary.database_tracked = true;
    summary.seconds = timer.ElapsedSeconds();
    return summary;
  }

  // The user's 2D keypoints and 3D markers.
  const TrackInputs inputs = LoadTrackInputs(options, actor, db);
  if (to_clear && to_clear->empty()) {
    VBC_LOG_INFO("{}: replacing its tracked poses (--replace)", folder.string());
    db.ClearTrackedPoses();
  } else if (to_clear) {
    VBC_LOG_INFO("{}: replacing the tracked poses of {} (--replace)", folder.string(), fmt::join(options.sequences, ", "));
    db.ClearTrackedPoses(*to_clear);
  }

  const std::vector<Camera> tracking_cameras = TrackingCameras(cameras, options.tracker.image_scale);
  if (tracking_cameras.front().width != cameras.front().width)
    VBC_LOG_INFO("tracking at {:.3f} of the images' size ({}x{})", ResolvedImageScale(cameras, options.tracker.image_scale),
                 tracking_cameras.front().width, tracking_cameras.front().height);
  FrameTracker tracker(options.tracker, actor, tracking_cameras);  // keeps a reference to them
  int total = 0;
  for (const SequenceInfo& s : todo) total += s.num_frames * (options.tracker.backward_pass ? 2 : 1);
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("track", total, progress_options);
  TrackingActor tracking_actor{actor.name, actor.skeleton.joint_names, actor.mesh.num_faces()};
  bool actor_stored = false;

  for (const SequenceInfo& s : todo) {
    Timer seq_timer;
    std::vector<int> frames_seen(cameras.size(), 0);
    const ObservationSource source = [&](int frame) {
      FrameObservation observation;
      if (options.markers_only) {
        observation.masks.resize(cameras.size());
        observation.gray.resize(cameras.size());
        observation.colour.resize(cameras.size());
        if (auto it = inputs.markers.find(frame); it != inputs.markers.end()) observation.markers = it->second;
      } else {
        observation = ReadTrackObservation(db, s.id, frame, options.tracker);
        inputs.AddTo(tracker, frame, &observation);
      }
      // A camera sees the actor in a frame when it has a mask or keypoints of it.
      std::vector<bool> sees(cameras.size(), false);
      for (size_t c = 0; c < cameras.size(); ++c) sees[c] = !observation.masks[c].empty();
      for (const PointTarget& k : observation.keypoints) sees[k.camera] = true;
      for (size_t c = 0; c < cameras.size(); ++c) frames_seen[c] += sees[c];
      return observation;
    };
    const std::vector<TrackedFrame> tracked = TrackSequence(tracker, s.num_frames, source, [&](const TrackedFrame&) { progress.Advance(); });
    const bool any_observed = std::any_of(tracked.begin(), tracked.end(), [](const TrackedFrame& t) { return t.status != FrameStatus::kUnobserved; });
    if (!any_observed)
      throw InputError(folder.string(), fmt::format("sequence '{}'", s.name),
                       fmt::format("no frame can be tracked: fewer than {} cameras show the actor in any frame (masks empty or "
                                   "covering the whole image: an unsegmented capture?) and no keypoints or markers are given; "
                                   "segment the capture or give --keypoints", options.tracker.min_cameras));

    // Poses and retrieval data, then one transaction.
    std::vector<TrackedFrameInput> frames(tracked.size());
    SequenceTrackSummary q;
    q.name = s.name;
    q.frames = s.num_frames;
    q.min_confidence = 1;
    double flow = 0;
    for (size_t i = 0; i < tracked.size(); ++i) {
      const TrackedFrame& t = tracked[i];
      TrackedFrameInput& f = frames[i];
      f.frame = t.frame;
      f.pose = FramePoseOf(actor, t.fit.pose);
      std::vector<RetrievalView> views = ComputeRetrievalViews(actor, cameras, t.fit.pose);
      for (RetrievalView& v : views) {
        f.registered.push_back(v.registered);
        f.visible_facets.push_back(std::move(v.visible_facets));
      }
      f.residual = t.fit.energy;
      f.confidence = std::clamp(t.confidence, 0.0, 1.0);
      f.status = FrameStatusName(t.status);
      q.reinitialized += t.status == FrameStatus::kReinitialized;
      q.limbs_searched += t.status == FrameStatus::kLimbsSearched;
      q.revised += t.status == FrameStatus::kRevised;
      if (t.status == FrameStatus::kUnobserved) {
        ++q.unobserved;
        q.unobserved_frames.push_back(t.frame);
      }
      q.mean_confidence += f.confidence / tracked.size();
      q.min_confidence = std::min(q.min_confidence, f.confidence);
      flow += t.flow_targets;
    }
    q.mean_flow_targets = static_cast<int>(flow / std::max<size_t>(1, tracked.size()));
    for (size_t c = 0; c < cameras.size(); ++c) {
      if (frames_seen[c] == 0 && !options.markers_only) q.cameras_never_seeing.push_back(cameras[c].name);
    }
    q.seconds_per_frame = seq_timer.ElapsedSeconds() / std::max(1, s.num_frames);
    db.WriteTrackedSequence(s.id, frames, tracking_actor, q.ToJson());
    if (!actor_stored && !options.actor_file.empty() &&
        fs::absolute(options.actor_file) != fs::absolute(folder / kDatabaseActorFileName)) {
      // The database carries the actor it is tracked with; the one it was filmed with stays beside it.
      const fs::path stored = folder / kDatabaseActorFileName;
      const fs::path captured = folder / kDatabaseCapturedActorFileName;
      if (fs::exists(stored) && !fs::exists(captured)) fs::copy_file(stored, captured);
      SaveActorGlb(actor, stored);
      db.RecordActorDigest(FileSha256Hex(stored));
    }
    actor_stored = true;
    summary.sequences.push_back(std::move(q));
  }
  progress.Finish();
  summary.database_tracked = db.tracked();
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

std::string TrackingErrorSummary::ToText() const {
  std::string s = "joint error against the true poses (16 canonical joints):\n";
  for (const Sequence& q : sequences) {
    s += fmt::format("  {:<24} {:4d} frames  mean {:5.2f} cm  p95 {:5.2f} cm  max {:6.2f} cm  frames > 15 cm: {}  "
                     "(mean {:.2f} cm with each joint's mean offset taken away)\n",
                     q.name, q.frames, q.mean_cm, q.p95_cm, q.max_cm, q.frames_over_15cm, q.offset_removed_mean_cm);
  }
  s += fmt::format("  all: mean {:.2f} cm, p95 {:.2f} cm, max {:.2f} cm, frames > 15 cm: {}\n", mean_cm, p95_cm, max_cm, frames_over_15cm);
  return s;
}

nlohmann::json TrackingErrorSummary::ToJson() const {
  nlohmann::json seqs = nlohmann::json::array();
  for (const Sequence& q : sequences) {
    seqs.push_back({{"name", q.name}, {"frames", q.frames}, {"mean_cm", q.mean_cm}, {"p95_cm", q.p95_cm},
                    {"max_cm", q.max_cm}, {"frames_over_15cm", q.frames_over_15cm}, {"per_joint_mean_cm", q.per_joint_mean_cm},
                    {"offset_removed_mean_cm", q.offset_removed_mean_cm}});
  }
  return {{"sequences", seqs}, {"mean_cm", mean_cm}, {"p95_cm", p95_cm}, {"max_cm", max_cm}, {"frames_over_15cm", frames_over_15cm}};
}

namespace {
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::ceil(p * v.size())) - (p > 0 ? 1 : 0));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

// The true body's frame: x from the right hip to the left, y from the pelvis toward the neck made
// orthogonal to x, z = x cross y. Rows are the axes.
Eigen::Matrix3d BodyFrame(const JointArrayF& truth) {
  const auto at = [&](CanonicalJoint j) { return truth[static_cast<int>(j)].cast<double>(); };
  const Vec3d x = (at(CanonicalJoint::kLeftHip) - at(CanonicalJoint::kRightHip)).normalized();
  Vec3d y = at(CanonicalJoint::kNeck) - at(CanonicalJoint::kPelvis);
  y = (y - y.dot(x) * x).normalized();
  Eigen::Matrix3d frame;
  frame.row(0) = x;
  frame.row(1) = y;
  frame.row(2) = x.cross(y);
  return frame;
}

// offset_removed_mean_cm of TrackingErrorSummary::Sequence from the errors in the body frame
// (per frame, per joint).
double OffsetRemovedMean(const std::vector<std::array<Vec3d, kNumCanonicalJoints>>& errors_in_body) {
  if (errors_in_body.empty()) return 0;
  double sum = 0;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    Vec3d mean = Vec3d::Zero();
    for (const auto& e : errors_in_body) mean += e[j] / errors_in_body.size();
    for (const auto& e : errors_in_body) sum += (e[j] - mean).norm();
  }
  return 100.0 * sum / (errors_in_body.size() * kNumCanonicalJoints);
}
}  // namespace

TrackingErrorSummary TrackingErrors(const fs::path& folder) {
  const Database db = Database::Open(folder, /*read_only=*/true);
  if (!db.HasTruePoses()) throw InputError(folder.string(), "", "has no true poses to measure the tracking against");
  TrackingErrorSummary summary;
  std::vector<double> all;
  for (const SequenceInfo& s : db.Sequences()) {
    TrackingErrorSummary::Sequence q;
    q.name = s.name;
    q.per_joint_mean_cm.assign(kNumCanonicalJoints, 0);
    std::vector<double> errors;
    std::vector<std::array<Vec3d, kNumCanonicalJoints>> errors_in_body;
    for (int f : db.CompletedFrames(s.id)) {
      const auto tracked = db.LoadFrameJoints(s.id, f, PoseKind::kTracked);
      const auto truth = db.LoadFrameJoints(s.id, f, PoseKind::kTrue);
      if (!tracked || !truth) continue;
      const Eigen::Matrix3d body = BodyFrame(*truth);
      errors_in_body.emplace_back();
      double worst = 0;
      for (int j = 0; j < kNumCanonicalJoints; ++j) {
        const Vec3d d = ((*tracked)[j] - (*truth)[j]).cast<double>();
        errors_in_body.back()[j] = body * d;
        const double e = 100.0 * d.norm();
        errors.push_back(e);
        q.per_joint_mean_cm[j] += e;
        worst = std::max(worst, e);
      }
      q.frames_over_15cm += worst > 15;
      ++q.frames;
    }
    if (q.frames == 0) continue;
    for (double& e : q.per_joint_mean_cm) e /= q.frames;
    q.mean_cm = std::accumulate(errors.begin(), errors.end(), 0.0) / errors.size();
    q.p95_cm = Percentile(errors, 0.95);
    q.max_cm = *std::max_element(errors.begin(), errors.end());
    q.offset_removed_mean_cm = OffsetRemovedMean(errors_in_body);
    summary.frames_over_15cm += q.frames_over_15cm;
    all.insert(all.end(), errors.begin(), errors.end());
    summary.sequences.push_back(std::move(q));
  }
  if (all.empty()) throw InputError(folder.string(), "", "has no frames with both a tracked and a true pose");
  summary.mean_cm = std::accumulate(all.begin(), all.end(), 0.0) / all.size();
  summary.p95_cm = Percentile(all, 0.95);
  summary.max_cm = *std::max_element(all.begin(), all.end());
  return summary;
}

}  // namespace vbc
