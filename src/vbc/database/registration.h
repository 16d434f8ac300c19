// Registration of a frame for retrieval (Xu et al. 2011, §5.1; DESIGN.md §4).
//
// A frame (16 canonical joints and the camera that sees it) is moved into the body's own frame:
// translate so the root (pelvis) is at the origin, then rotate about the vertical axis (+Y) so the
// body faces +Z. The same transform is applied to the camera centre, so the camera keeps its
// position relative to the body. Registered values of two frames are then comparable wherever and
// whichever way the two bodies stood in the world.
//
// Facing direction (defined once, here):
//   left    = (left_hip - right_hip) + (left_shoulder - right_shoulder), projected onto y = 0
//   forward = normalize(cross(left, up)) with up = +Y
// An actor at rest (left = +X) therefore faces +Z, as the world convention says. When the body lies
// on its side (the horizontal part of `left` shorter than kMinHorizontal times its length) the
// spine gives the facing instead: forward = horizontal part of (pelvis -> neck), which points the
// way the lying body's front would face when it stands up.
//
// registered_from_world = R_y(-theta) * T(-pelvis), theta = atan2(forward.x, forward.z).
#pragma once

#include <array>

#include "vbc/body/body_parts.h"
#include "vbc/geometry/types.h"

namespace vbc {

// A frame-view in registered coordinates (the precomputed retrieval data of the database).
struct RegisteredFrame {
  std::array<Vec3f, kNumCanonicalJoints> joints;  // canonical joints, registered, metres
  Vec3f camera_center = Vec3f::Zero();            // camera centre, registered, metres
};

using CanonicalJointPositions = std::array<Vec3d, kNumCanonicalJoints>;

// Facing direction of a body (unit, horizontal) as defined above.
Vec3d BodyFacingInWorld(const CanonicalJointPositions& canonical_joints_in_world);

// registered_from_world for a frame whose canonical joints are at these world positions.
Rigid3d RegistrationTransform(const CanonicalJointPositions& canonical_joints_in_world);

// Registered joints and camera centre of one frame-view.
RegisteredFrame RegisterFrame(const CanonicalJointPositions& canonical_joints_in_world,
                              const Vec3d& camera_center_in_world);

}  // namespace vbc
