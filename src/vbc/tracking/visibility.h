// Which surface points a camera sees at a pose: the posed mesh's depth buffer and the test of a
// point against it (the flow, colour and appearance-model steps share them).
#pragma once

#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/raster/rasterizer.h"

namespace vbc {

// Depth and face ids of the mesh at `positions` in `camera` (no labels, no coverage).
RasterBuffers RasterizeDepth(const Camera& camera, const std::vector<Vec3f>& positions,
                             const std::vector<Vec3i>& faces);

// Whether `point` is the surface `buffers` show at its pixel: in front of the camera, inside the
// image, and within `tolerance_m` of the depth there. Sets its projection and nearest pixel.
bool VisibleInBuffers(const Camera& camera, const RasterBuffers& buffers, const Vec3f& point,
                      Vec2d* pixel, int* x, int* y, double tolerance_m = 0.01);

}  // namespace vbc
