// CPU z-buffer rasterizer of a triangle mesh seen by a Camera. Produces per-pixel depth, face id,
// perspective-correct barycentrics, body-part label and coverage; the raster stage under the
// paper's visibility score (Xu et al. 2011, §5) and the warps of §6.
//
// Conventions (see also geometry/types.h and camera/camera.h):
//  - Projection is the undistorted pinhole u = fx x/z + cx, v = fy y/z + cy; the camera's lens
//    distortion is IGNORED (the buffers are undistorted images).
//  - Pixel (0,0) is the centre of the top-left pixel; pixel centres are at integer coordinates.
//  - Coverage follows the top-left fill rule (as Direct3D / OpenGL): a sample exactly on an edge
//    belongs to the triangle only when the edge is a top or a left edge, so two triangles sharing
//    an edge never both cover, nor both miss, a sample on it. Vertices are snapped to 1/256 of a
//    sample before the coverage test, which is then exact (integer edge functions).
//  - Front faces wind counter-clockwise seen from outside: a face (a, b, c) is front-facing when
//    its normal (b - a) x (c - a) points toward the camera centre. Culling is off by default.
//  - Triangles crossing the near plane z = near_plane are clipped against it (and, far off
//    screen, against a guard band), so the part in front of the camera is rendered.
//  - Barycentrics (b0, b1, b2) are those of the original face (a, b, c) at the point where the
//    pixel's ray meets the face's plane: point = b0 a + b1 b + b2 c with b0 = 1 - b1 - b2
//    (perspective-correct). Only (b1, b2) are stored.
//
// Supersampling s x s: each pixel holds s x s samples on a regular grid at offsets
// ((i + 0.5) / s - 0.5, (j + 0.5) / s - 0.5). The coverage mask is the covered fraction x 255
// (rounded); depth, face id, label and barycentrics are those of the FRONT-MOST covered sample
// (smallest depth), with barycentrics evaluated at that sample's position so they stay inside
// the face. With s = 1 the single sample is the pixel centre.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct RasterOptions {
  // Samples per pixel along each axis (s x s per pixel); 1..8. Coverage becomes fractional.
  int supersample = 1;
  // Skip back faces (faces whose CCW normal points away from the camera).
  bool cull_back_faces = false;
  // Per face, nonzero = skip it when it is a back face (e.g. ClosedSurfaceFaces: the faces of
  // closed surfaces, where culling changes nothing); null = as cull_back_faces says. Not owned: it
  // must outlive the Rasterize call and hold one entry per face.
  const std::vector<uint8_t>* cull_faces = nullptr;
  // Near clipping plane, camera z in metres; > 0. Geometry closer than this is clipped away.
  double near_plane = 0.01;
  // Compute RasterBuffers::barycentrics (deferred, only for visible pixels).
  bool compute_barycentrics = false;
  // Compute RasterBuffers::labels from the per-face labels (255 everywhere without labels).
  bool compute_labels = true;
  // Compute RasterBuffers::coverage.
  bool compute_coverage = true;
  // Rasterize horizontal bands of the image concurrently with TBB (the result is identical).
  bool parallel = false;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// Scratch reused between calls (keep one RasterBuffers per thread to avoid reallocation).
struct RasterScratch {
  struct Vertex {
    int64_t sx, sy;       // snapped sample-grid position, 1/256 sample units
    double inv_z;         // 1 / z
    float x, y, z;        // camera frame, metres
    bool simple;          // in front of the near plane and inside the guard band
  };
  std::vector<Vertex> vertices;
  std::vector<float> sample_inv_depth;  // s > 1 only: per sample 1/z (0 = empty)
  std::vector<int32_t> sample_face;     // s > 1 only: per sample face id (-1 = empty)
  std::vector<double> face_planes;      // 9 per face, for the barycentric resolve
};

// Row-major buffers of width x height pixels, index = y * width + x.
struct RasterBuffers {
  int width = 0;
  int height = 0;
  // Camera z (metres) of the visible surface; +infinity where empty.
  std::vector<float> depth;
  // Index into the face list of the visible face; -1 where empty.
  std::vector<int32_t> face_id;
  // (b1, b2) of the visible face (b0 = 1 - b1 - b2); (0, 0) where empty. Only with
  // RasterOptions::compute_barycentrics, otherwise left empty.
  std::vector<Vec2f> barycentrics;
  // Per-face label of the visible face (e.g. a BodyPart); 255 where empty or without labels. Only
  // with RasterOptions::compute_labels, otherwise left empty.
  std::vector<uint8_t> labels;
  // 0 (empty) .. 255 (fully covered); the covered sample fraction x 255 with supersampling.
  // Only with RasterOptions::compute_coverage, otherwise left empty.
  std::vector<uint8_t> coverage;

  RasterScratch scratch;

  int Index(int x, int y) const { return y * width + x; }
};

inline constexpr uint8_t kNoRasterLabel = 255;

// Fast rasterizer: vertices transformed and snapped once, integer edge functions stepped over each
// triangle's bounding box, 1/z of the face's plane linear in screen space (from the unsnapped
// face, so depth is the exact ray-plane depth up to float rounding), then a resolve pass that
// converts 1/z to depth and computes labels / barycentrics only for visible pixels from the face
// id. `face_labels` is empty or has one label per face. Throws InputError when a face index is out
// of range or the label count does not match.
void Rasterize(const RasterOptions& options, const Camera& camera,
               const std::vector<Vec3f>& positions_in_world, const std::vector<Vec3i>& faces,
               const std::vector<uint8_t>& face_labels, RasterBuffers* buffers);

// Plain reference: for every face and every sample in its projected bounding box (the whole image
// when it crosses the near plane), intersects the sample's ray with the face in double precision
// and keeps the nearest hit in front of the near plane. Same outputs and conventions as Rasterize
// except the fill rule (samples exactly on an edge go to the first face drawn). Slow; for tests.
void RasterizeReference(const RasterOptions& options, const Camera& camera,
                        const std::vector<Vec3f>& positions_in_world,
                        const std::vector<Vec3i>& faces, const std::vector<uint8_t>& face_labels,
                        RasterBuffers* buffers);

}  // namespace vbc
