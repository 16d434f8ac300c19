// The actor's silhouette in a camera: the skinned mesh in a pose, rasterized (lens distortion
// ignored, as the rasterizer does).
#pragma once

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"

namespace vbc {

// CV_8UC1 of the camera's size, 255 where the posed mesh covers the pixel centre.
cv::Mat RenderSilhouette(const Actor& actor, const Camera& camera, const Pose& pose);
// The same from the mesh's vertices already posed (world).
cv::Mat RenderSilhouette(const Actor& actor, const Camera& camera, const std::vector<Vec3f>& positions);
// The mesh's vertices in `pose` (linear blend skinning).
std::vector<Vec3f> PosedVertices(const Actor& actor, const Pose& pose);

}  // namespace vbc
