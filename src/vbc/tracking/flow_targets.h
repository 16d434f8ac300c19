// The appearance term's targets (paper §4; Gall et al. 2009 match features between consecutive
// frames): surface points visible in a camera at the previous time step, followed into the
// current image by pyramidal Lucas-Kanade optical flow with a forward-backward check. Pulling the
// model's points onto them keeps a limb's twist, which the silhouettes cannot see.
#pragma once

#include <vector>

#include "vbc/tracking/frame_tracker.h"

namespace vbc {

// Targets for the sample vertices visible at `previous_pose` in each camera with both images.
std::vector<PointTarget> FlowTargets(const FrameTracker& tracker, const Pose& previous_pose,
                                     const FrameObservation& previous,
                                     const FrameObservation& current);

}  // namespace vbc
