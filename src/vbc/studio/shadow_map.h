// Shadow map of a directional studio light: the posed actor rasterized (depth only) by a distant,
// narrow perspective camera looking along the light at the actor's bounding sphere, which is close
// to an orthographic projection. Lookups use percentage-closer filtering with a depth bias and a
// normal offset (in texels) against self-shadowing acne.
#pragma once

#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"
#include "vbc/raster/rasterizer.h"

namespace vbc {

class ShadowMap {
 public:
  // Renders the map: `size` x `size` texels covering the bounding sphere (centre, radius metres)
  // of `positions` seen from `direction_to_light` (world, nonzero). `buffers` is scratch.
  void Build(const Vec3f& direction_to_light, const std::vector<Vec3f>& positions,
             const std::vector<Vec3i>& faces, const Vec3f& sphere_center, float sphere_radius,
             int size, RasterBuffers* buffers);

  // Fraction of light reaching a world point with unit normal `normal` (facing the light or not),
  // in [0, 1]: (2 pcf_radius + 1)^2 depth comparisons around its projection. Points outside the
  // map are lit.
  float Visibility(const Vec3f& point_in_world, const Vec3f& normal, float bias_m,
                   float normal_offset_texels, int pcf_radius) const;

  const Camera& light_camera() const { return camera_; }
  // Size of one texel at the sphere's centre, metres.
  float texel_m() const { return texel_m_; }
  const std::vector<float>& depth() const { return depth_; }

 private:
  Camera camera_;
  Eigen::Matrix<float, 3, 4> cam_from_world_ = Eigen::Matrix<float, 3, 4>::Zero();
  std::vector<float> depth_;
  int size_ = 0;
  float texel_m_ = 0;
  float fx_ = 0, cx_ = 0;
};

}  // namespace vbc
