#include "vbc/tracking/visibility.h"

#include <cmath>

namespace vbc {

RasterBuffers RasterizeDepth(const Camera& camera, const std::vector<Vec3f>& positions,
                             const std::vector<Vec3i>& faces) {
  RasterOptions options;
  options.compute_labels = false;
  options.compute_coverage = false;
  RasterBuffers buffers;
  Rasterize(options, camera, positions, faces, {}, &buffers);
  return buffers;
}

bool VisibleInBuffers(const Camera& camera, const RasterBuffers& buffers, const Vec3f& point,
                      Vec2d* pixel, int* x, int* y, double tolerance_m) {
  double depth = 0;
  if (!camera.Project(point.cast<double>(), pixel, &depth)) return false;
  *x = static_cast<int>(std::lround(pixel->x()));
  *y = static_cast<int>(std::lround(pixel->y()));
  if (*x < 0 || *y < 0 || *x >= buffers.width || *y >= buffers.height) return false;
  return std::abs(buffers.depth[buffers.Index(*x, *y)] - depth) <= tolerance_m;
}

}  // namespace vbc
