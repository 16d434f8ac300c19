// Where a sequence's tracking starts (paper §4): from keypoints or markers when a user gives them,
// otherwise a global search: the rest pose at the silhouettes' visual-hull centre, turned to
// several root orientations, each optimized briefly; the best explains the masks.
#pragma once

#include <optional>
#include <vector>

#include "vbc/tracking/frame_tracker.h"
#include "vbc/tracking/limb_search.h"

namespace vbc {

// The point nearest, in least squares, to the rays through the masks' centroids; nullopt with
// fewer than two cameras that see the actor.
std::optional<Vec3d> VisualHullCentre(const FrameObservation& observation,
                                      const std::vector<Camera>& cameras);

// Parameters of the rest pose with hanging arms, turned by `yaw_rad` about +Y with the rest mesh's
// centroid at `centre`.
std::vector<double> RestPoseAt(const FrameTracker& tracker, const Vec3d& centre, double yaw_rad);

// Parameters with the root placed and turned so that the pelvis and the hips (and shoulders)
// agree with 3D joint positions (skeleton joint -> world position); nullopt when the pelvis or
// both hips are missing.
std::optional<std::vector<double>> RootFromJoints(const FrameTracker& tracker,
                                                  const std::vector<std::pair<int, Vec3d>>& joints);

// 3D joints triangulated (linear, DLT) from the keypoints of two or more cameras.
std::vector<std::pair<int, Vec3d>> TriangulateKeypoints(const FrameObservation& observation,
                                                        const std::vector<Camera>& cameras,
                                                        double min_confidence);

// The global search: every start's body and trunk fitted with `outer_iterations`; the best of
// them (and the best facing the other way, when almost as good) get their limbs searched and
// everything fitted; the better by silhouette IoU is refined and returned.
// `extra_starts` are tried too (e.g. the previous pose when recovering).
FrameFit GlobalSearch(const FrameTracker& tracker, const FrameObservation& observation,
                      const std::vector<std::vector<double>>& extra_starts, int outer_iterations);

}  // namespace vbc
