// Plain per-sample reference of Rasterize: a ray per sample, intersected with each face in double.
#include <algorithm>
#include <cmath>
#include <limits>

#include "vbc/raster/rasterizer.h"
#include "vbc/util/exception.h"

namespace vbc {

void RasterizeReference(const RasterOptions& options, const Camera& camera,
                        const std::vector<Vec3f>& positions_in_world,
                        const std::vector<Vec3i>& faces, const std::vector<uint8_t>& face_labels,
                        RasterBuffers* buffers) {
  options.Check();
  camera.Check("RasterizeReference");
  VBC_CHECK(face_labels.empty() || face_labels.size() == faces.size());
  const int s = options.supersample;
  const int width = camera.width, height = camera.height;
  const int sample_width = width * s, sample_height = height * s;
  const double inf = std::numeric_limits<double>::infinity();

  // Per sample: nearest hit depth, face and barycentrics.
  const int64_t num_samples = static_cast<int64_t>(sample_width) * sample_height;
  std::vector<double> sample_depth(num_samples, inf);
  std::vector<int32_t> sample_face(num_samples, -1);
  std::vector<Vec2d> sample_bary(num_samples, Vec2d::Zero());
  // Pixel coordinate of sample index k along one axis.
  const auto sample_to_pixel = [s](int k) { return (k + 0.5) / s - 0.5; };

  for (int32_t f = 0; f < static_cast<int32_t>(faces.size()); ++f) {
    Vec3d v[3];
    for (int k = 0; k < 3; ++k) {
      VBC_CHECK(faces[f][k] >= 0 && faces[f][k] < static_cast<int>(positions_in_world.size()));
      v[k] = camera.cam_from_world * positions_in_world[faces[f][k]].cast<double>();
    }
    const Vec3d e1 = v[1] - v[0], e2 = v[2] - v[0];
    // Front faces have their CCW normal toward the camera centre (the origin).
    const bool cull = options.cull_faces ? (*options.cull_faces)[f] != 0 : options.cull_back_faces;
    if (cull && e1.cross(e2).dot(v[0]) >= 0) continue;

    // Samples to test: the projected bounding box, or everything when the face crosses the near
    // plane (its projection is then unbounded).
    int x_begin = 0, x_end = sample_width, y_begin = 0, y_end = sample_height;
    if (v[0].z() > options.near_plane && v[1].z() > options.near_plane &&
        v[2].z() > options.near_plane) {
      double min_u = inf, max_u = -inf, min_v = inf, max_v = -inf;
      for (const Vec3d& p : v) {
        const Vec2d pixel = camera.ProjectUndistortedCam(p);
        min_u = std::min(min_u, pixel.x());
        max_u = std::max(max_u, pixel.x());
        min_v = std::min(min_v, pixel.y());
        max_v = std::max(max_v, pixel.y());
      }
      // Sample k sits at pixel (k + 0.5) / s - 0.5, i.e. k = (u + 0.5) s - 0.5.
      x_begin = static_cast<int>(std::max(0.0, std::floor((min_u + 0.5) * s - 0.5) - 1));
      x_end = static_cast<int>(std::min<double>(sample_width, std::ceil((max_u + 0.5) * s) + 1));
      y_begin = static_cast<int>(std::max(0.0, std::floor((min_v + 0.5) * s - 0.5) - 1));
      y_end = static_cast<int>(std::min<double>(sample_height, std::ceil((max_v + 0.5) * s) + 1));
    }

    for (int sy = y_begin; sy < y_end; ++sy) {
      for (int sx = x_begin; sx < x_end; ++sx) {
        // Ray through the sample (camera frame, z = 1), Moller-Trumbore intersection.
        const Vec3d d((sample_to_pixel(sx) - camera.cx) / camera.fx,
                      (sample_to_pixel(sy) - camera.cy) / camera.fy, 1.0);
        const Vec3d p = d.cross(e2);
        const double det = e1.dot(p);
        if (det == 0) continue;
        const Vec3d t_vec = -v[0];
        const double b1 = t_vec.dot(p) / det;
        const Vec3d q = t_vec.cross(e1);
        const double b2 = d.dot(q) / det;
        if (b1 < 0 || b2 < 0 || b1 + b2 > 1) continue;
        const double depth = e2.dot(q) / det;  // ray parameter = camera z since d.z = 1
        if (depth < options.near_plane) continue;
        const int64_t i = static_cast<int64_t>(sy) * sample_width + sx;
        if (depth < sample_depth[i]) {
          sample_depth[i] = depth;
          sample_face[i] = f;
          sample_bary[i] = Vec2d(b1, b2);
        }
      }
    }
  }

  // Per pixel: front-most covered sample and the covered fraction.
  const int64_t num_pixels = static_cast<int64_t>(width) * height;
  buffers->width = width;
  buffers->height = height;
  buffers->depth.assign(num_pixels, std::numeric_limits<float>::infinity());
  buffers->face_id.assign(num_pixels, -1);
  buffers->labels.assign(options.compute_labels ? num_pixels : 0, kNoRasterLabel);
  buffers->coverage.assign(options.compute_coverage ? num_pixels : 0, 0);
  buffers->barycentrics.assign(options.compute_barycentrics ? num_pixels : 0, Vec2f::Zero());
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      int covered = 0;
      int64_t best = -1;
      for (int j = 0; j < s; ++j) {
        for (int k = 0; k < s; ++k) {
          const int64_t i = static_cast<int64_t>(y * s + j) * sample_width + x * s + k;
          if (sample_face[i] < 0) continue;
          ++covered;
          if (best < 0 || sample_depth[i] < sample_depth[best]) best = i;
        }
      }
      if (best < 0) continue;
      const int64_t i = static_cast<int64_t>(y) * width + x;
      const int32_t f = sample_face[best];
      buffers->depth[i] = static_cast<float>(sample_depth[best]);
      buffers->face_id[i] = f;
      if (options.compute_labels && !face_labels.empty()) buffers->labels[i] = face_labels[f];
      if (options.compute_coverage)
        buffers->coverage[i] = static_cast<uint8_t>((covered * 255 + s * s / 2) / (s * s));
      if (options.compute_barycentrics) buffers->barycentrics[i] = sample_bary[best].cast<float>();
    }
  }
}

}  // namespace vbc
