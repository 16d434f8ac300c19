// The actor posed and rasterized in a camera (a target or a source view of synthesis), and what
// synthesis derives from such a view: visible vertices, occlusion edges, deghosting's band.
// Pixel centres are at integer coordinates; projections ignore lens distortion, as the
// rasterizer does.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/raster/rasterizer.h"

namespace vbc::synthesis {

constexpr uint8_t kNone = kNoBodyPart;

struct MeshView {
  Camera camera;
  std::vector<Vec3f> positions;  // posed, world
  std::vector<Vec3f> normals;    // posed, world
  std::vector<Vec3f> irradiance;  // per vertex, the lighting's (relighting; empty without)
  RasterBuffers buffers;
  int width = 0, height = 0;
  uint8_t Label(int x, int y) const { return buffers.labels[y * width + x]; }
  float Depth(int x, int y) const { return buffers.depth[y * width + x]; }
};

// The actor posed and rasterized by `camera`; `cull_faces` (one flag per face, or null) says whose
// back faces are skipped.
MeshView RenderMesh(const Actor& actor, const Pose& pose, const Camera& camera, int supersample,
                    bool barycentrics, const std::vector<uint8_t>* cull_faces);

// Whether a surface point (world) is on `view`'s z-buffer where it projects (undistorted, as the
// rasterizer projects).
bool CentroidVisible(const MeshView& view, const Vec3f& point);

// Pixel box that `points` (world) project into, as the rasterizer projects them (no distortion),
// with a pixel's margin and clipped to the image; the whole image when one lies behind the camera.
cv::Rect ProjectedBox(const Camera& camera, const std::vector<Vec3f>& points);

// Projection of vertex `i` and whether it is the visible surface there (its part is the pixel's
// label and it lies on the z-buffer).
bool VisibleVertex(const MeshView& view, const Actor& actor, int i, Vec2d* pixel);

// connected[a][b]: body parts a and b are joined (ConnectedBodyParts).
using ConnectedParts = std::array<std::array<bool, kNumBodyParts>, kNumBodyParts>;
ConnectedParts MakeConnectedParts();

// Whether neighbouring pixels a and b of `view` lie across an occlusion edge: both on the mesh, and
// a depth jump between them or parts that are not connected (an arm over the torso).
inline bool OcclusionEdge(const MeshView& view, const ConnectedParts& connected, double depth_edge_m, int ax, int ay,
                          int bx, int by) {
  const uint8_t l = view.Label(ax, ay), m = view.Label(bx, by);
  if (l == kNone || m == kNone) return false;
  return std::abs(view.Depth(bx, by) - view.Depth(ax, ay)) > depth_edge_m || (m != l && !connected[l][m]);
}

// Pixels on both sides of the occlusion edges (OcclusionEdge) inside the foreground.
cv::Mat OcclusionEdges(const MeshView& view, const ConnectedParts& connected, double depth_edge_m);

// `mask` (CV_8UC1) dilated (radius > 0) or eroded (radius < 0) by a disc of |radius| pixels.
cv::Mat MorphDisc(const cv::Mat& mask, int radius);

// Occlusion edges inside the foreground, dilated by `radius` (deghosting's band; none for radius <= 0).
cv::Mat DiscontinuityMask(const MeshView& view, const ConnectedParts& connected, double depth_edge_m, int radius);

// The paper's deghosting radius is in pixels of its 1296-pixel-wide cameras.
int DeghostRadius(int paper_px, int source_width);

// A source's foreground mask eroded by `mask_erode_px` (in the paper's pixels, like deghosting),
// so the silhouette's rim, where the actor is mixed with the backdrop, is not used.
cv::Mat ErodedSourceMask(const cv::Mat& mask, int mask_erode_px);

// Farthest-point samples of each part's vertices on the rest mesh: constraint vertices spread
// over the whole part.
std::vector<std::vector<int>> ConstraintVertices(const Actor& actor, int per_part);

// Bilinear samples of a CV_8UC3 and a CV_8UC1 image at (x, y), pixel centres at integers.
inline cv::Vec3b SampleBilinear(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const int xa = std::max(x0, 0), ya = std::max(y0, 0);
  const cv::Vec3b& a = image.at<cv::Vec3b>(ya, xa);
  const cv::Vec3b& b = image.at<cv::Vec3b>(ya, x1);
  const cv::Vec3b& c = image.at<cv::Vec3b>(y1, xa);
  const cv::Vec3b& d = image.at<cv::Vec3b>(y1, x1);
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + fx * (b[k] - a[k]);
    const float bottom = c[k] + fx * (d[k] - c[k]);
    out[k] = cv::saturate_cast<uint8_t>(top + fy * (bottom - top));
  }
  return out;
}

inline float SampleBilinear1(const cv::Mat& image, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const float fx = x - x0, fy = y - y0;
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const int xa = std::max(x0, 0), ya = std::max(y0, 0);
  const float a = image.at<uint8_t>(ya, xa), b = image.at<uint8_t>(ya, x1);
  const float c = image.at<uint8_t>(y1, xa), d = image.at<uint8_t>(y1, x1);
  const float top = a + fx * (b - a), bottom = c + fx * (d - c);
  return top + fy * (bottom - top);
}

}  // namespace vbc::synthesis
