// The image regions of the people that 2D keypoints show (the keypoints a database keeps, `vbc db
// import --keypoints`): per camera and frame, capsules along each person's bones and discs at
// its keypoints, as wide as a fraction of that person's torso in that image, generous enough to
// hold the whole body (hands beyond the wrists, feet, hair). `vbc db segment` takes its median
// plate from the pixels outside them, so that an actor who stays in one place (balancing,
// talking) does not become the background of his own plate, and before any tracking uses the
// actor's own region as its shape prior (segmentation/prior_refinement.h): outside it nothing is
// the actor, and thin capsules along his confident bones certainly are.
//
// The actor is, per camera, the most confident person of the sequence's first frame with
// keypoints, then in each frame the person nearest the previous frame's choice (a passer-by is
// not followed).
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/segmentation/prior_refinement.h"
#include "vbc/tracking/keypoints_io.h"

namespace vbc {

class Database;
struct SequenceInfo;

struct KeypointRegionOptions {
  // A bone's capsule radius and a keypoint's disc radius, as a fraction of the person's torso
  // (neck to mid-hip) in the image; without both, of a third of the keypoints' box diagonal.
  double radius = 0.35;
  double hand_radius = 0.6;  // discs at the wrists, the hand beyond them
  double min_confidence = 0.05;  // keypoints below are not drawn
  // The prior's sure part: capsules of this fraction of the torso along the bones whose keypoints
  // have at least sure_confidence.
  double sure_radius = 0.08;
  double sure_confidence = 0.3;
};

class KeypointRegions {
 public:
  // The keypoints the database keeps for `sequence`; nullopt when it keeps none.
  static std::optional<KeypointRegions> Load(const Database& db, const SequenceInfo& sequence,
                                             const KeypointRegionOptions& options = {});

  // Every person's region in camera `camera` at the sequence's frame `frame`: CV_8UC1 of the
  // camera's size, 255 inside; all 0 where the camera has no keypoints for that frame.
  cv::Mat People(int frame, int camera) const;

  // The actor's shape prior in camera `camera` at frame `frame` (`unknown_plate` as
  // ShapePrior's, may be empty); nullopt where the camera has no keypoints of him.
  std::optional<ShapePrior> ActorPrior(int frame, int camera, const cv::Mat& unknown_plate) const;

 private:
  KeypointRegionOptions options_;
  std::vector<cv::Size> sizes_;                                       // per camera
  std::vector<std::map<int, std::vector<PersonKeypoints>>> frames_;  // camera -> source frame -> people
  std::vector<KeypointJoint> map_;
  int first_frame_ = 0;
  std::vector<std::map<int, int>> actor_;  // camera -> source frame -> index of the actor
};

}  // namespace vbc
