// `vbc db check-tracking`: a tracking checked against what other tools measured on the same
// footage, for real captures that have no true poses: the tracked canonical joints reprojected
// onto 2D keypoints (OpenPose-style JSON per camera; pixels, per camera) and their distance to
// 3D markers (TRC; centimetres, per joint). Keypoints and markers are not joint centres and
// carry their own errors, so these bound the tracking's error rather than measure it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

struct TrackingCheckOptions {
  std::string sequence;                   // empty: the database's only sequence
  std::filesystem::path keypoints_dir;    // empty: no keypoint check
  std::string keypoint_model = "auto";
  double min_keypoint_confidence = 0.3;   // keypoints below are not counted
  std::filesystem::path markers_file;     // empty: no marker check
  std::string markers_up = "auto";        // see ReadMarkersInDatabaseWorld
  void Check() const;
};

struct TrackingCheck {
  std::string sequence;
  int frames = 0;
  struct CameraCheck {
    std::string name;
    int keypoints = 0;      // confident keypoints of the tracked person compared
    double median_px = 0, mean_px = 0, p90_px = 0;
  };
  std::vector<CameraCheck> cameras;  // with keypoints
  int keypoints = 0;
  double median_px = 0;              // over all cameras
  int marker_frames = 0;
  double marker_mean_cm = 0, marker_median_cm = 0, marker_max_cm = 0;
  std::vector<double> marker_per_joint_mean_cm;  // 16, CanonicalJoint order; NaN without markers
  std::string ToText() const;
  Json ToJson() const;
};

// InputError when the database is not tracked, has no such sequence, or neither check is asked.
TrackingCheck CheckTracking(const TrackingCheckOptions& options, const std::filesystem::path& database_folder);

}  // namespace vbc
