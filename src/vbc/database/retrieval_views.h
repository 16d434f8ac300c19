// What retrieval needs of every view of a tracked frame (paper §5.1): the registered canonical
// joints and camera centre, and the facets of the tracked mesh the camera sees. Computed the same
// way for the virtual studio's capture and for `vbc track`.
#pragma once

#include <vector>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/database/catalog.h"
#include "vbc/database/registration.h"
#include "vbc/raster/visibility.h"

namespace vbc {

struct RetrievalView {
  RegisteredFrame registered;
  FacetBitset visible_facets;  // actor.mesh.num_faces() bits
};

// One entry per camera, for the actor in `pose` (cameras in parallel when `parallel`).
std::vector<RetrievalView> ComputeRetrievalViews(const Actor& actor,
                                                 const std::vector<Camera>& cameras,
                                                 const Pose& pose, bool parallel = true);

// The 16 canonical joints of `pose` in world coordinates.
CanonicalJointPositions CanonicalJointsOfPose(const Actor& actor, const Pose& pose);

// `pose` as the catalog stores it: the full pose and its canonical joints.
FramePose FramePoseOf(const Actor& actor, const Pose& pose);

}  // namespace vbc
