#include "vbc/studio/shadow_map.h"

#include <algorithm>
#include <cmath>

namespace vbc {

void ShadowMap::Build(const Vec3f& direction_to_light, const std::vector<Vec3f>& positions,
                      const std::vector<Vec3i>& faces, const Vec3f& sphere_center,
                      float sphere_radius, int size, RasterBuffers* buffers) {
  // A camera far along the light (20 sphere radii, at least 10 m) whose field of view just holds
  // the sphere: rays within the map are parallel to a fraction of a degree.
  const Vec3d to_light = direction_to_light.cast<double>().normalized();
  const double radius = std::max(0.05, static_cast<double>(sphere_radius));
  const double distance = std::max(10.0, 20 * radius);
  const Vec3d center = sphere_center.cast<double>();
  const double half_angle = std::asin(std::min(0.99, 1.02 * radius / distance));
  const Vec3d up = std::abs(to_light.y()) > 0.95 ? Vec3d::UnitZ() : Vec3d::UnitY();
  camera_ = LookAtCamera("shadow", center + distance * to_light, center, up,
                         2 * half_angle * 180 / M_PI, size, size);
  size_ = size;
  fx_ = static_cast<float>(camera_.fx);
  cx_ = static_cast<float>(camera_.cx);
  texel_m_ = static_cast<float>(distance / camera_.fx);
  cam_from_world_.leftCols<3>() = camera_.cam_from_world.linear().cast<float>();
  cam_from_world_.col(3) = camera_.cam_from_world.translation().cast<float>();

  RasterOptions options;
  options.compute_labels = false;
  options.compute_coverage = false;
  options.parallel = true;
  Rasterize(options, camera_, positions, faces, {}, buffers);
  depth_.swap(buffers->depth);
}

float ShadowMap::Visibility(const Vec3f& point_in_world, const Vec3f& normal, float bias_m,
                            float normal_offset_texels, int pcf_radius) const {
  if (size_ == 0) return 1.0f;
  const Vec3f p = point_in_world + (normal_offset_texels * texel_m_) * normal;
  const Vec3f q = cam_from_world_.leftCols<3>() * p + cam_from_world_.col(3);
  if (q.z() <= 0) return 1.0f;
  const float inv_z = 1.0f / q.z();
  // Bilinearly weighted comparisons over (2r + 2)^2 texels around the projection: a box filter
  // of width 2r + 1 texels, continuous as the point moves (no stair steps at texel borders).
  const float fu = fx_ * q.x() * inv_z + cx_, fv = fx_ * q.y() * inv_z + cx_;
  if (!(fu > -pcf_radius - 1.f && fv > -pcf_radius - 1.f && fu < size_ + pcf_radius &&
        fv < size_ + pcf_radius))
    return 1.0f;
  const int u0 = static_cast<int>(std::floor(fu)), v0 = static_cast<int>(std::floor(fv));
  const float ax = fu - u0, ay = fv - v0;
  const float limit = q.z() - bias_m;
  float lit = 0;
  for (int dv = -pcf_radius; dv <= pcf_radius + 1; ++dv) {
    const int y = v0 + dv;
    const float wy = dv == -pcf_radius ? 1 - ay : (dv == pcf_radius + 1 ? ay : 1.f);
    for (int du = -pcf_radius; du <= pcf_radius + 1; ++du) {
      const int x = u0 + du;
      const float wx = du == -pcf_radius ? 1 - ax : (du == pcf_radius + 1 ? ax : 1.f);
      const bool visible = x < 0 || y < 0 || x >= size_ || y >= size_ ||
                           depth_[static_cast<size_t>(y) * size_ + x] >= limit;
      lit += visible ? wx * wy : 0.f;
    }
  }
  const float taps = static_cast<float>((2 * pcf_radius + 1) * (2 * pcf_radius + 1));
  return lit / taps;
}

}  // namespace vbc
