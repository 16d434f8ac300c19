// The limb search (paper §4's re-initialization, per limb): each limb in turn (arms, legs) tries a
// set of rotations of its root (shoulder, hip) and bends of its middle joint (elbow, knee) and
// keeps the one whose silhouettes fit best (IoU): a discrete search that a local fit started far
// from the limb's pose needs. Arms also try twists about the upper arm, fit their best candidate
// of each elbow bend briefly, and raise or lower the clavicle.
#pragma once

#include <vector>

#include "vbc/tracking/frame_tracker.h"

namespace vbc {

// Sets the shoulders so that the upper arms hang (slightly out), whatever the actor's rest pose.
void SetArmsHanging(const FrameTracker& tracker, std::vector<double>* x);

// The parameters `x` with every limb searched in turn.
std::vector<double> SearchLimbs(const FrameTracker& tracker, const FrameObservation& observation,
                                std::vector<double> x);

}  // namespace vbc
