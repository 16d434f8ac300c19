#include "vbc/database/retrieval_views.h"

#include "vbc/raster/rasterizer.h"
#include "vbc/util/parallel.h"

namespace vbc {

CanonicalJointPositions CanonicalJointsOfPose(const Actor& actor, const Pose& pose) {
  const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
  CanonicalJointPositions p;
  for (int c = 0; c < kNumCanonicalJoints; ++c) p[c] = world[actor.canonical_joints[c]].translation();
  return p;
}

FramePose FramePoseOf(const Actor& actor, const Pose& pose) {
  FramePose f;
  f.pose = pose;
  const CanonicalJointPositions joints = CanonicalJointsOfPose(actor, pose);
  for (int c = 0; c < kNumCanonicalJoints; ++c) f.joints_in_world[c] = joints[c].cast<float>();
  return f;
}

std::vector<RetrievalView> ComputeRetrievalViews(const Actor& actor,
                                                 const std::vector<Camera>& cameras,
                                                 const Pose& pose, bool parallel) {
  const CanonicalJointPositions joints = CanonicalJointsOfPose(actor, pose);
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  std::vector<RetrievalView> views(cameras.size());
  auto one = [&](int64_t c) {
    views[c].registered = RegisterFrame(joints, cameras[c].CenterInWorld());
    RasterOptions raster;
    raster.compute_labels = false;
    raster.compute_coverage = false;
    RasterBuffers buffers;
    Rasterize(raster, cameras[c], positions, actor.mesh.faces, {}, &buffers);
    ComputeVisibleFacets(VisibilityOptions{}, buffers, actor.mesh.num_faces(), &views[c].visible_facets);
  };
  if (parallel) {
    ParallelFor(static_cast<int64_t>(cameras.size()), one);
  } else {
    for (size_t c = 0; c < cameras.size(); ++c) one(static_cast<int64_t>(c));
  }
  return views;
}

}  // namespace vbc
