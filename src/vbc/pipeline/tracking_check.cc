#include "vbc/pipeline/tracking_check.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "vbc/body/body_parts.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/pipeline/track_inputs.h"
#include "vbc/tracking/keypoints_io.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

void TrackingCheckOptions::Check() const {
  if (keypoints_dir.empty() && markers_file.empty())
    VBC_THROW_INPUT("check-tracking: give --keypoints DIR or --markers FILE.trc (or both)");
  if (!keypoints_dir.empty() && !fs::is_directory(keypoints_dir))
    VBC_THROW_INPUT("--keypoints {}: no such folder", keypoints_dir.string());
  if (!markers_file.empty() && !fs::is_regular_file(markers_file))
    VBC_THROW_INPUT("--markers {}: no such file", markers_file.string());
  if (!(min_keypoint_confidence >= 0 && min_keypoint_confidence <= 1))
    VBC_THROW_INPUT("check-tracking: min_keypoint_confidence = {} must be in [0, 1]", min_keypoint_confidence);
}

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0;
  for (double x : v) s += x;
  return s / v.size();
}

// The distances of one person's confident keypoints to the projected joints.
std::vector<double> KeypointDistances(const CanonicalJointPixels& person, const std::array<Vec2d, kNumCanonicalJoints>& projected,
                                      const std::array<bool, kNumCanonicalJoints>& in_front, double min_confidence) {
  std::vector<double> d;
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    if (person.confidence[j] >= min_confidence && in_front[j]) d.push_back((person.pixel[j] - projected[j]).norm());
  }
  return d;
}

}  // namespace

TrackingCheck CheckTracking(const TrackingCheckOptions& options, const fs::path& folder) {
  options.Check();
  const Database db = Database::Open(folder);
  const std::vector<SequenceInfo> sequences = db.Sequences();
  const SequenceInfo* sequence = nullptr;
  for (const SequenceInfo& s : sequences) {
    if (options.sequence.empty() ? sequences.size() == 1 : s.name == options.sequence) sequence = &s;
  }
  if (sequence == nullptr)
    throw InputError(folder.string(), "", options.sequence.empty()
                                               ? fmt::format("{} sequences: choose one with --sequence", sequences.size())
                                               : fmt::format("no sequence '{}'", options.sequence));
  TrackingCheck check;
  check.sequence = sequence->name;
  // Keypoint and marker files number the frames of the take the sequence was imported from.
  const int first_frame = ImportFirstFrame(db, *sequence);
  std::vector<CanonicalJointPositions> tracked(sequence->num_frames);
  for (int f = 0; f < sequence->num_frames; ++f) {
    const auto joints = db.LoadFrameJoints(sequence->id, f, PoseKind::kTracked);
    if (!joints)
      throw InputError(folder.string(), fmt::format("sequence '{}'", sequence->name), fmt::format("frame {} has no tracked pose: run vbc track first", f));
    for (int j = 0; j < kNumCanonicalJoints; ++j) tracked[f][j] = (*joints)[j].cast<double>();
  }
  check.frames = sequence->num_frames;
  const std::vector<Camera>& cameras = db.Cameras();

  if (!options.keypoints_dir.empty()) {
    std::vector<std::string> names;
    for (const Camera& c : cameras) names.push_back(c.name);
    const KeypointFrames read = ReadKeypointFolder(options.keypoints_dir, names, KeypointModelFromString(options.keypoint_model));
    const std::vector<KeypointJoint> map = CanonicalKeypointMap(read.model);
    std::vector<double> all;
    for (size_t c = 0; c < cameras.size(); ++c) {
      std::vector<double> distances;
      for (int f = 0; f < sequence->num_frames; ++f) {
        auto it = read.frames[c].find(first_frame + f);
        if (it == read.frames[c].end()) continue;
        std::array<Vec2d, kNumCanonicalJoints> projected;
        std::array<bool, kNumCanonicalJoints> in_front;
        for (int j = 0; j < kNumCanonicalJoints; ++j) in_front[j] = cameras[c].Project(tracked[f][j], &projected[j]);
        // Of several people, the tracked one: the nearest to the tracked joints.
        std::vector<double> best;
        double best_median = std::numeric_limits<double>::infinity();
        for (const PersonKeypoints& person : it->second) {
          std::vector<double> d = KeypointDistances(CanonicalJointsOfPerson(person, map), projected, in_front, options.min_keypoint_confidence);
          const double m = Percentile(d, 0.5);
          if (!d.empty() && m < best_median) best_median = m, best = std::move(d);
        }
        distances.insert(distances.end(), best.begin(), best.end());
      }
      if (distances.empty()) continue;
      check.cameras.push_back({cameras[c].name, static_cast<int>(distances.size()), Percentile(distances, 0.5), Mean(distances), Percentile(distances, 0.9)});
      all.insert(all.end(), distances.begin(), distances.end());
    }
    if (all.empty())
      throw InputError(options.keypoints_dir.string(), "", fmt::format("no confident keypoint for the frames of sequence '{}'", sequence->name));
    check.keypoints = static_cast<int>(all.size());
    check.median_px = Percentile(all, 0.5);
  }

  check.marker_per_joint_mean_cm.assign(kNumCanonicalJoints, std::numeric_limits<double>::quiet_NaN());
  if (!options.markers_file.empty()) {
    const std::vector<CanonicalJointPositions> rows = ReadMarkersInDatabaseWorld(options.markers_file, options.markers_up, db, *sequence);
    std::vector<double> all;
    std::vector<std::vector<double>> per_joint(kNumCanonicalJoints);
    for (int f = 0; f < sequence->num_frames && first_frame + f < static_cast<int>(rows.size()); ++f) {
      bool any = false;
      for (int j = 0; j < kNumCanonicalJoints; ++j) {
        if (!rows[first_frame + f][j].allFinite()) continue;
        const double d = 100 * (rows[first_frame + f][j] - tracked[f][j]).norm();
        all.push_back(d);
        per_joint[j].push_back(d);
        any = true;
      }
      check.marker_frames += any;
    }
    if (all.empty())
      throw InputError(options.markers_file.string(), "", fmt::format("no marker row for the frames of sequence '{}'", sequence->name));
    check.marker_mean_cm = Mean(all);
    check.marker_median_cm = Percentile(all, 0.5);
    check.marker_max_cm = *std::max_element(all.begin(), all.end());
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      if (!per_joint[j].empty()) check.marker_per_joint_mean_cm[j] = Mean(per_joint[j]);
    }
  }
  return check;
}

std::string TrackingCheck::ToText() const {
  std::string s = fmt::format("sequence '{}', {} frames\n", sequence, frames);
  if (keypoints > 0) {
    s += fmt::format("tracked joints reprojected onto the keypoints: median {:.1f} px over {} keypoints\n", median_px, keypoints);
    for (const CameraCheck& c : cameras)
      s += fmt::format("  {}: median {:.1f} px, mean {:.1f}, 90th percentile {:.1f} ({} keypoints)\n", c.name, c.median_px, c.mean_px, c.p90_px, c.keypoints);
  }
  if (marker_frames > 0) {
    s += fmt::format("tracked joints against the markers: mean {:.1f} cm, median {:.1f}, max {:.1f} ({} frames)\n", marker_mean_cm,
                     marker_median_cm, marker_max_cm, marker_frames);
    std::string joints;
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      if (!std::isnan(marker_per_joint_mean_cm[j]))
        joints += fmt::format("{}{} {:.1f}", joints.empty() ? "" : ", ", CanonicalJointName(static_cast<CanonicalJoint>(j)), marker_per_joint_mean_cm[j]);
    }
    s += "  per joint (cm): " + joints + "\n";
  }
  return s;
}

Json TrackingCheck::ToJson() const {
  Json cams = Json::array();
  for (const CameraCheck& c : cameras)
    cams.push_back({{"camera", c.name}, {"keypoints", c.keypoints}, {"median_px", c.median_px}, {"mean_px", c.mean_px}, {"p90_px", c.p90_px}});
  Json per_joint = Json::object();
  for (int j = 0; j < kNumCanonicalJoints; ++j) {
    if (!std::isnan(marker_per_joint_mean_cm[j])) per_joint[CanonicalJointName(static_cast<CanonicalJoint>(j))] = marker_per_joint_mean_cm[j];
  }
  Json j = {{"sequence", sequence}, {"frames", frames}};
  if (keypoints > 0) j["keypoints"] = {{"count", keypoints}, {"median_px", median_px}, {"cameras", cams}};
  if (marker_frames > 0)
    j["markers"] = {{"frames", marker_frames}, {"mean_cm", marker_mean_cm}, {"median_cm", marker_median_cm}, {"max_cm", marker_max_cm}, {"per_joint_mean_cm", per_joint}};
  return j;
}

}  // namespace vbc
