// The actor's silhouette in a camera: the skinned mesh in a pose, rasterized (lens distortion
// ignored, as the rasterizer does).
#pragma once

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"

namespace vbc {

// CV_8UC1 of the camera's size, 255 where the posed mesh covers the pixel centre.
cv::Mat RenderSilhouette(const Actor& actor, const Camera& camera, const Pose& pose);

}  // namespace vbc
