// `vbc track`: performance capture of a database from its own images (paper §4, DESIGN.md §10).
// Reads each sequence's masks and images (and the user's 2D keypoints or 3D markers), tracks it
// with the tracking stage, and writes the tracked poses with their retrieval data into the
// catalog, one transaction per sequence: a killed run resumes at the first sequence not written.
// The studio's true poses are never read by the tracker; TrackingErrors measures against them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/shard.h"
#include "vbc/tracking/frame_tracker.h"

namespace vbc {

struct TrackDatabaseOptions {
  // The actor to track with (a .glb); empty = the database's actor.glb.
  std::filesystem::path actor_file;
  // Sequences to track (names); empty = all not tracked yet.
  std::vector<std::string> sequences;
  // OpenPose-style keypoint JSON, one folder per camera (empty = none).
  std::filesystem::path keypoints_dir;
  std::string keypoint_model = "auto";  // auto, body_25, body_25b, coco
  // OpenSim/Pose2Sim TRC markers (empty = none); frame i of every sequence is the TRC's row i.
  std::filesystem::path markers_file;
  std::string markers_up = "auto";  // the TRC's up axis relative to the calibration: auto, y, z
  // Track from the markers alone, the masks, images and keypoints left unread: another tool's
  // poses (TRC, EasyMocap keypoints3d/, vbc poses .json) become the database's tracked poses,
  // fitted onto the actor's skeleton within its joint limits (inverse kinematics). Needs
  // markers_file.
  bool markers_only = false;
  // Replace tracked poses the database already has (from its capture or an earlier tracking).
  bool replace = false;
  TrackerOptions tracker;
  bool quiet = false;  // no progress bar
  // --shard I/N: track only sequences I, I+N, ... of the run's (--sequences, else all, in the
  // database's order) into DB/shards/track-I-of-N (a copy of the catalog beside links to DB's
  // files; shard.h); `vbc db merge DB` folds the shards in. Tracking runs forward through a
  // sequence, so shards split by sequence, never within one. Not sharded by default.
  ShardSpec shard;
  void Check() const;
};

struct SequenceTrackSummary {
  std::string name;
  int frames = 0;
  int limbs_searched = 0;
  int reinitialized = 0;
  int revised = 0;  // frames the backward pass fitted better
  int unobserved = 0;
  double mean_confidence = 0;   // mean silhouette IoU
  double min_confidence = 0;
  double seconds_per_frame = 0;
  int mean_flow_targets = 0;
  std::vector<int> unobserved_frames;
  std::vector<std::string> cameras_never_seeing;  // cameras whose masks never show the actor
  nlohmann::json ToJson() const;
};

struct TrackDatabaseSummary {
  std::vector<SequenceTrackSummary> sequences;  // tracked now
  std::vector<std::string> skipped;             // already tracked (resume)
  bool database_tracked = false;                // every sequence tracked now
  double seconds = 0;
  std::string ToText() const;
  nlohmann::json ToJson() const;
};

TrackDatabaseSummary TrackDatabase(const TrackDatabaseOptions& options,
                                   const std::filesystem::path& database_folder);
// TrackDatabase of one shard (options.shard; track_shard.cc).
TrackDatabaseSummary TrackShard(const TrackDatabaseOptions& options, const std::filesystem::path& database_folder);

// The tracked poses' canonical joints against the true poses (virtual studio databases).
struct TrackingErrorSummary {
  struct Sequence {
    std::string name;
    int frames = 0;
    double mean_cm = 0, p95_cm = 0, max_cm = 0;  // over frames x 16 joints
    int frames_over_15cm = 0;
    std::vector<double> per_joint_mean_cm;  // 16, CanonicalJoint order
    // The mean error left when each joint's mean offset from the truth, in the true body's frame
    // (hips and trunk), is taken away: what differs frame to frame. Tracked with another actor's
    // skeleton, much of the error is such an offset: the two rigs place a joint differently.
    double offset_removed_mean_cm = 0;
  };
  std::vector<Sequence> sequences;
  double mean_cm = 0, p95_cm = 0, max_cm = 0;
  int frames_over_15cm = 0;
  std::string ToText() const;
  nlohmann::json ToJson() const;
};
// InputError when the database has no true or no tracked poses.
TrackingErrorSummary TrackingErrors(const std::filesystem::path& database_folder);

}  // namespace vbc
