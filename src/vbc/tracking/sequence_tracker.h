// A sequence of time steps tracked in order (paper §4): the first from keypoints, markers or a
// global search; each next one from a constant-velocity prediction, with the previous frame's
// surface points followed by optical flow. A time step whose silhouettes fit worse than usual
// (TrackerOptions::limb_search_iou) searches its limbs again; one whose silhouettes no longer fit
// (recover_iou) is re-initialized by the global search instead of drifting on. Both thresholds
// come down with what the sequence shows it can reach (its best running median IoU, less a
// margin): a template fitted to a real person explains his masks less well than the studio's
// own actor does its renderings, and that is no reason to search every time step. Then, unless
// TrackerOptions::backward_pass is off, the sequence is fitted again from its last time step
// backwards, each time step from the one after it, keeping the better fit of the two: the one
// that explains the silhouettes better, or, when they tie, whose surface colours agree better with
// the appearance model the whole forward pass has learned.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "vbc/tracking/frame_tracker.h"

namespace vbc {

enum class FrameStatus {
  kTracked,        // fitted from the previous time step
  kLimbsSearched,  // fitted from the previous time step after a search of the limbs
  kInitialized,    // first time step (or after unobserved ones): global search
  kReinitialized,  // the prediction lost the actor; recovered by the wider search
  kRevised,        // the backward pass, fitting it from the next time step, fitted it better
  kUnobserved,     // fewer than TrackerOptions::min_cameras cameras see the actor: not tracked
};
const char* FrameStatusName(FrameStatus status);

struct TrackedFrame {
  int frame = 0;
  FrameStatus status = FrameStatus::kTracked;
  FrameFit fit;            // for kUnobserved: the last pose held, iou empty
  double confidence = 0;   // mean silhouette IoU over the cameras used; 0 when unobserved
  int cameras_used = 0;
  int flow_targets = 0;
  double seconds = 0;
  std::string note;        // why a frame is unobserved or was re-initialized
};

using ObservationSource = std::function<FrameObservation(int frame)>;

// Tracks frames 0..num_frames-1; `on_frame` (may be empty) is called after each frame of each
// pass (num_frames times, twice with the backward pass), with the frame as it stands.
std::vector<TrackedFrame> TrackSequence(const FrameTracker& tracker, int num_frames,
                                        const ObservationSource& source,
                                        const std::function<void(const TrackedFrame&)>& on_frame);

}  // namespace vbc
