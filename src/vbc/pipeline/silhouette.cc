#include "vbc/pipeline/silhouette.h"

#include "vbc/body/skinning.h"
#include "vbc/raster/rasterizer.h"

namespace vbc {

std::vector<Vec3f> PosedVertices(const Actor& actor, const Pose& pose) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  return positions;
}

cv::Mat RenderSilhouette(const Actor& actor, const Camera& camera, const Pose& pose) {
  return RenderSilhouette(actor, camera, PosedVertices(actor, pose));
}

cv::Mat RenderSilhouette(const Actor& actor, const Camera& camera, const std::vector<Vec3f>& positions) {
  RasterOptions raster;
  raster.compute_coverage = false;
  raster.compute_labels = false;
  RasterBuffers buffers;
  Rasterize(raster, camera, positions, actor.mesh.faces, {}, &buffers);
  cv::Mat silhouette(buffers.height, buffers.width, CV_8UC1);
  for (int i = 0; i < buffers.width * buffers.height; ++i) silhouette.data[i] = buffers.face_id[i] >= 0 ? 255 : 0;
  return silhouette;
}

}  // namespace vbc
