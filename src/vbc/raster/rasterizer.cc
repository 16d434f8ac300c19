#include "vbc/raster/rasterizer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

void RasterOptions::Check() const {
  if (supersample < 1 || supersample > 8)
    VBC_THROW_INPUT("RasterOptions::supersample = {} must be in 1..8", supersample);
  if (!(near_plane > 0) || !std::isfinite(near_plane))
    VBC_THROW_INPUT("RasterOptions::near_plane = {} must be positive and finite", near_plane);
}

namespace {

using Vec4d = Eigen::Vector4d;

// Vertices are snapped to 1/kSubSteps of a sample; edge functions are exact int64 products.
constexpr int kSubBits = 8;
constexpr int64_t kSubSteps = int64_t{1} << kSubBits;
// Half-width (samples) of the guard band around the sample grid; beyond it triangles are clipped
// so that the snapped coordinates keep int64 edge functions exact.
constexpr double kGuardBandSamples = 8192.0;

// A triangle corner in the sample grid, ready for the coverage test.
struct ScreenVertex {
  int64_t x, y;  // 1/kSubSteps sample units
};

// 1/z of a face's plane as an exact linear function of the sample position:
// 1/z(X, Y) = a X + b Y + c. Computed from the unsnapped camera-frame face, so depth is that of
// the true ray-plane intersection (snapping only affects coverage).
// Samples up to half a snapping step outside the face are clamped to its 1/z range
// [min_inv_z, max_inv_z], which matters for faces seen nearly edge-on.
struct DepthPlane {
  double a, b, c;
  double min_inv_z, max_inv_z;
};

// Where a band of sample rows is drawn: 1/z (0 = empty, larger = nearer) and face id per sample.
// Inclusive rectangle of samples touched by some triangle's bounding box.
struct SampleRect {
  int x_min = std::numeric_limits<int>::max(), x_max = -1;
  int y_min = std::numeric_limits<int>::max(), y_max = -1;
  bool Empty() const { return x_max < x_min || y_max < y_min; }
  void Extend(int x0, int x1, int y0, int y1) {
    x_min = std::min(x_min, x0);
    x_max = std::max(x_max, x1);
    y_min = std::min(y_min, y0);
    y_max = std::max(y_max, y1);
  }
};

struct SampleTarget {
  float* inv_depth;
  int32_t* face;
  int width, height;
  int y_begin, y_end;   // rows [y_begin, y_end) of this band
  SampleRect* touched;  // grown by every drawn triangle's clamped bounding box
};

// Maps camera-frame points to sample-grid coordinates: sample (X, Y) sits at pixel
// ((X + 0.5) / s - 0.5, (Y + 0.5) / s - 0.5).
struct SampleProjection {
  double fx, fy, cx, cy;  // pinhole scaled to the sample grid
  double near_plane;
  int width, height;      // sample grid size

  SampleProjection(const Camera& camera, int s, double near) {
    fx = camera.fx * s;
    fy = camera.fy * s;
    cx = (camera.cx + 0.5) * s - 0.5;
    cy = (camera.cy + 0.5) * s - 0.5;
    near_plane = near;
    width = camera.width * s;
    height = camera.height * s;
  }

  ScreenVertex Snap(const Vec3d& p_cam) const {
    const double inv_z = 1.0 / p_cam.z();
    const double x = fx * p_cam.x() * inv_z + cx;
    const double y = fy * p_cam.y() * inv_z + cy;
    return {std::llround(x * kSubSteps), std::llround(y * kSubSteps)};
  }

  // The plane through camera-frame points v0, v1, v2: with the ray d(X, Y) = ((X - cx) / fx,
  // (Y - cy) / fy, 1), 1/z = n.d / n.v0 where n = (v1 - v0) x (v2 - v0). False when the plane
  // passes through the camera centre (the face is seen edge-on).
  bool FacePlane(const Vec3d& v0, const Vec3d& v1, const Vec3d& v2, DepthPlane* plane) const {
    const Vec3d n = (v1 - v0).cross(v2 - v0);
    const double k = n.dot(v0);
    if (k == 0) return false;
    const double inv_k = 1.0 / k;
    plane->a = n.x() / fx * inv_k;
    plane->b = n.y() / fy * inv_k;
    plane->c = (n.z() - n.x() * cx / fx - n.y() * cy / fy) * inv_k;
    return true;
  }

  // Clip planes a.(x, y, z) + d >= 0 inside: the near plane, then the guard band's four sides.
  std::array<Vec4d, 5> ClipPlanes() const {
    const double g = kGuardBandSamples;
    return {Vec4d(0, 0, 1, -near_plane),
            Vec4d(fx, 0, cx + g, 0),                  // X >= -g
            Vec4d(-fx, 0, width + g - cx, 0),         // X <= width + g
            Vec4d(0, fy, cy + g, 0),                  // Y >= -g
            Vec4d(0, -fy, height + g - cy, 0)};       // Y <= height + g
  }
};

inline int64_t FloorDivSub(int64_t v) { return v >> kSubBits; }
inline int64_t CeilDivSub(int64_t v) { return -((-v) >> kSubBits); }

// Top-left rule for a triangle with positive area (x right, y down): the edge i -> j is a left
// edge when it goes up, a top edge when it is horizontal and goes right. Other edges exclude
// samples lying exactly on them, which the -1 bias does on integer edge functions.
inline int64_t FillBias(const ScreenVertex& a, const ScreenVertex& b) {
  const int64_t dx = b.x - a.x, dy = b.y - a.y;
  return (dy < 0 || (dy == 0 && dx > 0)) ? 0 : -1;
}

// Rasterizes one triangle into the rows of `target`: integer edge functions stepped over the
// clamped bounding box, 1/z as a screen-space plane, depth test on 1/z (greater is nearer).
inline void RasterTriangle(const SampleTarget& target, ScreenVertex v0, ScreenVertex v1,
                           ScreenVertex v2, const DepthPlane& plane, int32_t face,
                           bool cull_back_faces) {
  int64_t area2 = (v1.x - v0.x) * (v2.y - v0.y) - (v2.x - v0.x) * (v1.y - v0.y);
  if (area2 == 0) return;
  // Positive area in y-down coordinates is clockwise on screen: a back face for CCW meshes.
  if (area2 > 0) {
    if (cull_back_faces) return;
  } else {
    std::swap(v1, v2);
    area2 = -area2;
  }

  // Bounding box of covered samples, clamped to the band.
  const int64_t min_x = std::min({v0.x, v1.x, v2.x}), max_x = std::max({v0.x, v1.x, v2.x});
  const int64_t min_y = std::min({v0.y, v1.y, v2.y}), max_y = std::max({v0.y, v1.y, v2.y});
  const int x_begin = static_cast<int>(std::max<int64_t>(CeilDivSub(min_x), 0));
  const int x_last = static_cast<int>(std::min<int64_t>(FloorDivSub(max_x), target.width - 1));
  const int y_begin = static_cast<int>(std::max<int64_t>(CeilDivSub(min_y), target.y_begin));
  const int y_last = static_cast<int>(std::min<int64_t>(FloorDivSub(max_y), target.y_end - 1));
  if (x_begin > x_last || y_begin > y_last) return;
  target.touched->Extend(x_begin, x_last, y_begin, y_last);

  // Edge functions E_ij(p) = (vj - vi) x (p - vi), >= 0 inside, at the box's first sample.
  const int64_t px = int64_t{x_begin} << kSubBits, py = int64_t{y_begin} << kSubBits;
  const ScreenVertex* vs[3] = {&v0, &v1, &v2};
  int64_t e_row[3], step_x[3], step_y[3];
  for (int k = 0; k < 3; ++k) {
    const ScreenVertex& a = *vs[k];
    const ScreenVertex& b = *vs[(k + 1) % 3];
    step_x[k] = -(b.y - a.y) * kSubSteps;
    step_y[k] = (b.x - a.x) * kSubSteps;
    e_row[k] = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x) + FillBias(a, b);
  }

  // 1/z relative to the box's first sample, evaluated in double.
  const double dzdx = plane.a, dzdy = plane.b;
  const double z_origin = plane.a * x_begin + plane.b * y_begin + plane.c;

  // Step over the box; a sample is inside when no biased edge function is negative.
  const int count_x = x_last - x_begin + 1;
  for (int y = y_begin; y <= y_last; ++y) {
    int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
    const double z_row = z_origin + dzdy * (y - y_begin);
    float* depth_row = target.inv_depth + static_cast<int64_t>(y) * target.width + x_begin;
    int32_t* face_row = target.face + static_cast<int64_t>(y) * target.width + x_begin;
    for (int i = 0; i < count_x; ++i) {
      // Branch-free: inside and nearer than what is stored.
      const float inv_z = static_cast<float>(
          std::clamp(z_row + dzdx * i, plane.min_inv_z, plane.max_inv_z));
      const bool pass = ((e0 | e1 | e2) >= 0) & (inv_z > depth_row[i]);
      depth_row[i] = pass ? inv_z : depth_row[i];
      face_row[i] = pass ? face : face_row[i];
      e0 += step_x[0];
      e1 += step_x[1];
      e2 += step_x[2];
    }
    e_row[0] += step_y[0];
    e_row[1] += step_y[1];
    e_row[2] += step_y[2];
  }
}

// Clips the camera-frame triangle against the planes it crosses (Sutherland-Hodgman) and
// rasterizes the resulting convex polygon as a fan. New vertices are computed from the inside
// end of each edge so that neighbouring faces clip their shared edge to the same point.
void RasterClippedTriangle(const SampleTarget& target, const SampleProjection& projection,
                           const std::array<Vec4d, 5>& planes, const Vec3d& a, const Vec3d& b,
                           const Vec3d& c, int32_t face, bool cull_back_faces) {
  constexpr int kMaxVertices = 3 + 5;
  Vec3d poly[kMaxVertices], next[kMaxVertices];
  int n = 3;
  poly[0] = a;
  poly[1] = b;
  poly[2] = c;
  for (const Vec4d& plane : planes) {
    double dist[kMaxVertices];
    bool any_out = false, any_in = false;
    for (int i = 0; i < n; ++i) {
      dist[i] = plane.head<3>().dot(poly[i]) + plane.w();
      (dist[i] >= 0 ? any_in : any_out) = true;
    }
    if (!any_in) return;
    if (!any_out) continue;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      if (dist[i] >= 0) next[m++] = poly[i];
      if ((dist[i] >= 0) != (dist[j] >= 0)) {
        const int in = dist[i] >= 0 ? i : j, out = dist[i] >= 0 ? j : i;
        const double t = dist[in] / (dist[in] - dist[out]);
        next[m++] = poly[in] + t * (poly[out] - poly[in]);
      }
    }
    n = m;
    std::copy(next, next + n, poly);
  }
  DepthPlane plane;
  if (!projection.FacePlane(a, b, c, &plane)) return;
  ScreenVertex screen[kMaxVertices];
  double min_z = std::numeric_limits<double>::infinity(), max_z = 0;
  for (int i = 0; i < n; ++i) {
    // Guard against rounding just below the near plane.
    poly[i].z() = std::max(poly[i].z(), projection.near_plane);
    screen[i] = projection.Snap(poly[i]);
    min_z = std::min(min_z, poly[i].z());
    max_z = std::max(max_z, poly[i].z());
  }
  plane.min_inv_z = 1.0 / max_z;
  plane.max_inv_z = 1.0 / min_z;
  for (int i = 1; i + 1 < n; ++i) {
    RasterTriangle(target, screen[0], screen[i], screen[i + 1], plane, face, cull_back_faces);
  }
}

// Transforms and snaps every vertex once (shared by the faces around it).
void PrepareVertices(const RasterOptions& options, const Camera& camera,
                     const SampleProjection& projection,
                     const std::vector<Vec3f>& positions_in_world,
                     std::vector<RasterScratch::Vertex>* vertices) {
  vertices->resize(positions_in_world.size());
  const Mat3d rotation = camera.cam_from_world.linear();
  const Vec3d translation = camera.cam_from_world.translation();
  const double guard = kGuardBandSamples;
  auto body = [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const Vec3d p = rotation * positions_in_world[i].cast<double>() + translation;
      RasterScratch::Vertex& v = (*vertices)[i];
      v.x = static_cast<float>(p.x());
      v.y = static_cast<float>(p.y());
      v.z = static_cast<float>(p.z());
      v.simple = false;
      v.sx = v.sy = 0;
      v.inv_z = 0;
      if (!(p.z() >= options.near_plane)) continue;
      const double inv_z = 1.0 / p.z();
      const double x = projection.fx * p.x() * inv_z + projection.cx;
      const double y = projection.fy * p.y() * inv_z + projection.cy;
      if (x < -guard || x > projection.width + guard || y < -guard ||
          y > projection.height + guard) {
        continue;
      }
      v.simple = true;
      v.sx = std::llround(x * kSubSteps);
      v.sy = std::llround(y * kSubSteps);
      v.inv_z = inv_z;
    }
  };
  if (options.parallel) {
    ParallelForRange(static_cast<int64_t>(vertices->size()), 4096, body);
  } else {
    body(0, static_cast<int64_t>(vertices->size()));
  }
}

// Rasterizes every face into one band of sample rows.
void RasterBand(const RasterOptions& options, const SampleProjection& projection,
                const std::vector<RasterScratch::Vertex>& vertices,
                const std::vector<Vec3i>& faces, const SampleTarget& target) {
  const std::array<Vec4d, 5> planes = projection.ClipPlanes();
  const int64_t band_min = int64_t{target.y_begin} << kSubBits;
  const int64_t band_max = int64_t{target.y_end - 1} << kSubBits;
  const int32_t num_faces = static_cast<int32_t>(faces.size());
  const uint8_t* cull_faces = options.cull_faces ? options.cull_faces->data() : nullptr;
  for (int32_t f = 0; f < num_faces; ++f) {
    const bool cull = cull_faces ? cull_faces[f] != 0 : options.cull_back_faces;
    const RasterScratch::Vertex& a = vertices[faces[f][0]];
    const RasterScratch::Vertex& b = vertices[faces[f][1]];
    const RasterScratch::Vertex& c = vertices[faces[f][2]];
    if (a.simple & b.simple & c.simple) {
      // Cheap rejection of faces outside the band before the full setup.
      if (std::max({a.sy, b.sy, c.sy}) < band_min || std::min({a.sy, b.sy, c.sy}) > band_max)
        continue;
      DepthPlane plane;
      if (!projection.FacePlane(Vec3d(a.x, a.y, a.z), Vec3d(b.x, b.y, b.z),
                                Vec3d(c.x, c.y, c.z), &plane)) {
        continue;
      }
      plane.min_inv_z = std::min({a.inv_z, b.inv_z, c.inv_z});
      plane.max_inv_z = std::max({a.inv_z, b.inv_z, c.inv_z});
      RasterTriangle(target, {a.sx, a.sy}, {b.sx, b.sy}, {c.sx, c.sy}, plane, f, cull);
    } else {
      RasterClippedTriangle(target, projection, planes, Vec3d(a.x, a.y, a.z),
                            Vec3d(b.x, b.y, b.z), Vec3d(c.x, c.y, c.z), f, cull);
    }
  }
}

// Per face: v2 x v0, v0 x v1 and (v1 - v0) x (v2 - v0) in the camera frame, so that the
// barycentrics of the point where the ray d meets the face's plane are b1 = d.c1 / d.n and
// b2 = d.c2 / d.n.
void PrepareFacePlanes(const std::vector<RasterScratch::Vertex>& vertices,
                       const std::vector<Vec3i>& faces, std::vector<double>* planes) {
  planes->resize(9 * faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto cam = [&](int k) {
      const RasterScratch::Vertex& v = vertices[faces[f][k]];
      return Vec3d(v.x, v.y, v.z);
    };
    const Vec3d v0 = cam(0), v1 = cam(1), v2 = cam(2);
    const Vec3d c1 = v2.cross(v0), c2 = v0.cross(v1), n = (v1 - v0).cross(v2 - v0);
    double* out = planes->data() + 9 * f;
    for (int k = 0; k < 3; ++k) {
      out[k] = c1[k];
      out[3 + k] = c2[k];
      out[6 + k] = n[k];
    }
  }
}

inline Vec2f FaceBarycentrics(const double* plane, double dx, double dy) {
  const double q1 = plane[0] * dx + plane[1] * dy + plane[2];
  const double q2 = plane[3] * dx + plane[4] * dy + plane[5];
  const double qn = plane[6] * dx + plane[7] * dy + plane[8];
  if (qn == 0) return Vec2f::Zero();
  const double inv = 1.0 / qn;
  return Vec2f(static_cast<float>(q1 * inv), static_cast<float>(q2 * inv));
}

void CheckMesh(const std::vector<Vec3f>& positions, const std::vector<Vec3i>& faces,
               const std::vector<uint8_t>& face_labels) {
  const int num_vertices = static_cast<int>(positions.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      if (faces[f][k] < 0 || faces[f][k] >= num_vertices)
        VBC_THROW_INPUT("Rasterize: face {} vertex {} = {} is out of range [0, {})", f, k,
                        faces[f][k], num_vertices);
    }
  }
  if (!face_labels.empty() && face_labels.size() != faces.size())
    VBC_THROW_INPUT("Rasterize: {} face labels for {} faces (expected one per face or none)",
                    face_labels.size(), faces.size());
}

void CheckCullFaces(const RasterOptions& options, const std::vector<Vec3i>& faces) {
  if (options.cull_faces && options.cull_faces->size() != faces.size())
    VBC_THROW_INPUT("Rasterize: {} cull flags for {} faces (expected one per face)",
                    options.cull_faces->size(), faces.size());
}

}  // namespace

void Rasterize(const RasterOptions& options, const Camera& camera,
               const std::vector<Vec3f>& positions_in_world, const std::vector<Vec3i>& faces,
               const std::vector<uint8_t>& face_labels, RasterBuffers* buffers) {
  options.Check();
  camera.Check("Rasterize");
  CheckMesh(positions_in_world, faces, face_labels);
  CheckCullFaces(options, faces);
  const int s = options.supersample;
  const int width = camera.width, height = camera.height;
  const int64_t num_pixels = static_cast<int64_t>(width) * height;
  RasterScratch& scratch = buffers->scratch;
  buffers->width = width;
  buffers->height = height;

  // Clear the targets: with s = 1 the output buffers hold 1/z and face ids directly.
  buffers->depth.assign(num_pixels, 0.0f);
  buffers->face_id.assign(num_pixels, -1);
  SampleRect touched;
  SampleTarget target{buffers->depth.data(), buffers->face_id.data(), width, height, 0, height,
                      &touched};
  if (s > 1) {
    const int64_t num_samples = num_pixels * s * s;
    scratch.sample_inv_depth.assign(num_samples, 0.0f);
    scratch.sample_face.assign(num_samples, -1);
    target = {scratch.sample_inv_depth.data(), scratch.sample_face.data(), width * s, height * s,
              0, height * s, &touched};
  }

  // Vertex transform, then the faces, in bands of rows when parallel.
  const SampleProjection projection(camera, s, options.near_plane);
  PrepareVertices(options, camera, projection, positions_in_world, &scratch.vertices);
  if (options.parallel) {
    constexpr int kBandRows = 32;
    const int num_bands = (target.height + kBandRows - 1) / kBandRows;
    std::vector<SampleRect> band_touched(num_bands);
    ParallelFor(num_bands, [&](int64_t band) {
      SampleTarget band_target = target;
      band_target.y_begin = static_cast<int>(band) * kBandRows;
      band_target.y_end = std::min(target.height, band_target.y_begin + kBandRows);
      band_target.touched = &band_touched[band];
      RasterBand(options, projection, scratch.vertices, faces, band_target);
    });
    for (const SampleRect& r : band_touched) {
      if (!r.Empty()) touched.Extend(r.x_min, r.x_max, r.y_min, r.y_max);
    }
  } else {
    RasterBand(options, projection, scratch.vertices, faces, target);
  }

  // Resolve samples to pixels inside the touched rectangle (everything else is empty).
  const bool want_labels = options.compute_labels;
  const bool want_coverage = options.compute_coverage;
  const bool want_bary = options.compute_barycentrics;
  const bool has_labels = !face_labels.empty();
  if (want_labels) buffers->labels.assign(num_pixels, kNoRasterLabel);
  else buffers->labels.clear();
  if (want_coverage) buffers->coverage.assign(num_pixels, 0);
  else buffers->coverage.clear();
  if (want_bary) {
    buffers->barycentrics.assign(num_pixels, Vec2f::Zero());
    PrepareFacePlanes(scratch.vertices, faces, &scratch.face_planes);
  } else {
    buffers->barycentrics.clear();
  }
  const float infinity = std::numeric_limits<float>::infinity();
  const int px_min = touched.Empty() ? 0 : touched.x_min / s;
  const int px_max = touched.Empty() ? -1 : touched.x_max / s;
  const int py_min = touched.Empty() ? height : touched.y_min / s;
  const int py_max = touched.Empty() ? height - 1 : touched.y_max / s;
  const double inv_fx = 1.0 / camera.fx, inv_fy = 1.0 / camera.fy;
  const int num_sub = s * s;

  auto resolve_rows = [&](int64_t row_begin, int64_t row_end) {
    for (int64_t y = row_begin; y < row_end; ++y) {
      float* depth = buffers->depth.data() + y * width;
      int32_t* face = buffers->face_id.data() + y * width;
      if (y < py_min || y > py_max) {
        std::fill(depth, depth + width, infinity);
        continue;
      }
      std::fill(depth, depth + px_min, infinity);
      std::fill(depth + px_max + 1, depth + width, infinity);
      if (s > 1) {
        // Front-most covered sample of each s x s block; its position for the barycentrics.
        for (int x = px_min; x <= px_max; ++x) {
          int covered = 0, best_j = 0, best_k = 0;
          float best_inv_z = 0.0f;
          int32_t best_face = -1;
          for (int j = 0; j < s; ++j) {
            const int64_t row = (y * s + j) * static_cast<int64_t>(target.width) + x * s;
            for (int k = 0; k < s; ++k) {
              const int32_t f = scratch.sample_face[row + k];
              if (f < 0) continue;
              ++covered;
              const float inv_z = scratch.sample_inv_depth[row + k];
              if (inv_z > best_inv_z) {
                best_inv_z = inv_z;
                best_face = f;
                best_j = j;
                best_k = k;
              }
            }
          }
          depth[x] = best_face >= 0 ? 1.0f / best_inv_z : infinity;
          face[x] = best_face;
          if (best_face < 0) continue;
          if (want_coverage) {
            buffers->coverage[y * width + x] =
                static_cast<uint8_t>((covered * 255 + num_sub / 2) / num_sub);
          }
          if (want_bary) {
            const double u = x + (best_k + 0.5) / s - 0.5, v = y + (best_j + 0.5) / s - 0.5;
            buffers->barycentrics[y * width + x] = FaceBarycentrics(
                scratch.face_planes.data() + 9 * static_cast<int64_t>(best_face),
                (u - camera.cx) * inv_fx, (v - camera.cy) * inv_fy);
          }
        }
      } else {
        // 1/z to depth; a plain loop the compiler vectorizes.
        for (int x = px_min; x <= px_max; ++x) {
          const float inv_z = depth[x];
          depth[x] = inv_z > 0.0f ? 1.0f / inv_z : infinity;
        }
        if (want_coverage) {
          uint8_t* coverage = buffers->coverage.data() + y * width;
          for (int x = px_min; x <= px_max; ++x) coverage[x] = face[x] >= 0 ? 255 : 0;
        }
        if (want_bary) {
          for (int x = px_min; x <= px_max; ++x) {
            if (face[x] < 0) continue;
            buffers->barycentrics[y * width + x] =
                FaceBarycentrics(scratch.face_planes.data() + 9 * static_cast<int64_t>(face[x]),
                                 (x - camera.cx) * inv_fx, (y - camera.cy) * inv_fy);
          }
        }
      }
      if (want_labels && has_labels) {
        uint8_t* labels = buffers->labels.data() + y * width;
        const uint8_t* label_of_face = face_labels.data();
        for (int x = px_min; x <= px_max; ++x) {
          const int32_t f = face[x];
          if (f >= 0) labels[x] = label_of_face[f];
        }
      }
    }
  };
  if (options.parallel) {
    ParallelForRange(height, 16, resolve_rows);
  } else {
    resolve_rows(0, height);
  }
}

}  // namespace vbc
