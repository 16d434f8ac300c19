#include "vbc/synthesis/ground_shadows.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "vbc/raster/rasterizer.h"

namespace vbc::synthesis {

cv::Mat GroundShadows(const ShadowOptions& shadows, const SceneOptions& scene, const ShadowCaster& caster,
                      const MeshView& target) {
  const int w = target.width, h = target.height;
  cv::Mat shadow = cv::Mat::zeros(h, w, CV_32FC1);
  const int lights = shadows.lights;
  if (lights == 0) return shadow;
  const Camera& camera = target.camera;
  const std::vector<Vec3f> posed = PosedCaster(caster, target.positions);
  std::vector<Vec3f> flat(posed.size());
  RasterBuffers buffers;
  RasterOptions raster;
  raster.compute_labels = false;
  raster.compute_coverage = false;
  // A floor point is in shadow where the flattened caster covers it; for a closed surface either
  // half of the flattened faces (seen from above, those facing toward or away from the light)
  // covers the same floor, so the other half is culled (with the full mesh as the caster, the
  // sample actor's frames were identical with and without culling).
  raster.cull_back_faces = true;
  // Lights spread over a disk of directions around the main light (golden-angle spiral).
  const Vec3d d = scene.light_dir.normalized();
  const Vec3d u = d.cross(Vec3d::UnitY()).norm() > 1e-6 ? d.cross(Vec3d::UnitY()).normalized() : Vec3d::UnitX();
  const Vec3d v = d.cross(u);
  const double spread = std::tan(shadows.spread_deg * M_PI / 180);
  for (int l = 0; l < lights; ++l) {
    const double r = spread * std::sqrt((l + 0.5) / lights), theta = 2.399963229728653 * l;
    Vec3d toward_light = (d + r * (std::cos(theta) * u + std::sin(theta) * v)).normalized();
    if (toward_light.y() < 0.05) toward_light = d;  // never a light at or below the horizon
    const Vec3f toward_floor = (-toward_light).cast<float>();
    for (size_t i = 0; i < flat.size(); ++i) {
      const Vec3f& p = posed[i];
      const float floor = static_cast<float>(scene.floor_y);
      const float s = std::max(0.0f, p.y() - floor) / -toward_floor.y();
      flat[i] = p + s * toward_floor;
      flat[i].y() = floor + 0.001f;
    }
    Rasterize(raster, camera, flat, caster.faces, {}, &buffers);
    // Only the box the flattened caster projects into can be covered.
    const cv::Rect box = ProjectedBox(camera, flat);
    for (int y = box.y; y < box.y + box.height; ++y) {
      float* row = shadow.ptr<float>(y);
      const int32_t* face = buffers.face_id.data() + static_cast<size_t>(y) * w;
      for (int x = box.x; x < box.x + box.width; ++x) row[x] += face[x] >= 0 ? 1.0f / lights : 0.0f;
    }
  }
  return shadow;
}

}  // namespace vbc::synthesis
