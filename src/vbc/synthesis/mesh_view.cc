#include "vbc/synthesis/mesh_view.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "vbc/body/mesh.h"
#include "vbc/body/skinning.h"

namespace vbc::synthesis {

MeshView RenderMesh(const Actor& actor, const Pose& pose, const Camera& camera, int supersample,
                    bool barycentrics, const std::vector<uint8_t>* cull_faces) {
  MeshView v;
  v.camera = camera;
  v.width = camera.width;
  v.height = camera.height;
  SkinMesh(actor.mesh.positions, actor.mesh.normals, actor.weights, SkinningTransforms(actor.skeleton, pose),
           &v.positions, &v.normals);
  // An actor without rest normals (relighting needs them): the posed mesh's own.
  if (v.normals.size() != v.positions.size()) v.normals = ComputeVertexNormals(v.positions, actor.mesh.faces, actor.mesh.weld);
  RasterOptions raster;
  raster.supersample = supersample;
  raster.compute_labels = true;
  raster.compute_coverage = supersample > 1;
  raster.compute_barycentrics = barycentrics;
  raster.cull_faces = cull_faces;
  Rasterize(raster, camera, v.positions, actor.mesh.faces, actor.face_parts, &v.buffers);
  return v;
}

bool CentroidVisible(const MeshView& view, const Vec3f& point) {
  const Vec3d pc = view.camera.cam_from_world * point.cast<double>();
  if (!(pc.z() > 1e-9)) return false;
  const Vec2d pixel = view.camera.ProjectUndistortedCam(pc);
  const int x = static_cast<int>(std::lround(pixel.x())), y = static_cast<int>(std::lround(pixel.y()));
  if (x < 0 || y < 0 || x >= view.width || y >= view.height) return false;
  return std::abs(pc.z() - view.Depth(x, y)) < 0.015 + 0.01 * pc.z();
}

cv::Rect ProjectedBox(const Camera& camera, const std::vector<Vec3f>& points) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  Eigen::AlignedBox2d box;
  for (const Vec3f& p : points) {
    const Vec3d c = camera.cam_from_world * p.cast<double>();
    if (!(c.z() > 1e-6)) return image;
    box.extend(camera.ProjectUndistortedCam(c));
  }
  if (box.isEmpty()) return cv::Rect();
  // Clamped before the conversion to int (a point near the camera's plane projects far out).
  const Vec2d low(-2, -2), high(camera.width + 2, camera.height + 2);
  const Vec2d lo = box.min().cwiseMax(low).cwiseMin(high), hi = box.max().cwiseMax(low).cwiseMin(high);
  return cv::Rect(cv::Point(static_cast<int>(std::floor(lo.x())) - 1, static_cast<int>(std::floor(lo.y())) - 1),
                  cv::Point(static_cast<int>(std::ceil(hi.x())) + 2, static_cast<int>(std::ceil(hi.y())) + 2)) &
         image;
}

bool VisibleVertex(const MeshView& view, const Actor& actor, int i, Vec2d* pixel) {
  double z = 0;
  if (!view.camera.Project(view.positions[i].cast<double>(), pixel, &z)) return false;
  // The rasterizer ignores distortion; so do these projections.
  const Vec3d pc = view.camera.cam_from_world * view.positions[i].cast<double>();
  *pixel = view.camera.ProjectUndistortedCam(pc);
  const int x = static_cast<int>(std::lround(pixel->x())), y = static_cast<int>(std::lround(pixel->y()));
  if (x < 0 || y < 0 || x >= view.width || y >= view.height) return false;
  if (view.Label(x, y) != actor.vertex_parts[i]) return false;
  const float depth = view.Depth(x, y);
  return std::abs(pc.z() - depth) < 0.015 + 0.01 * pc.z();
}

ConnectedParts MakeConnectedParts() {
  ConnectedParts connected{};
  for (const auto& [a, b] : ConnectedBodyParts()) {
    connected[static_cast<int>(a)][static_cast<int>(b)] = true;
    connected[static_cast<int>(b)][static_cast<int>(a)] = true;
  }
  return connected;
}

cv::Mat OcclusionEdges(const MeshView& view, const ConnectedParts& connected, double depth_edge_m) {
  cv::Mat edges = cv::Mat::zeros(view.height, view.width, CV_8UC1);
  for (int y = 0; y < view.height; ++y) {
    uint8_t* e = edges.ptr<uint8_t>(y);
    for (int x = 0; x < view.width; ++x) {
      if (view.Label(x, y) == kNone) continue;
      for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
        const int nx = x + dx, ny = y + dy;
        if (nx >= view.width || ny >= view.height) continue;
        if (OcclusionEdge(view, connected, depth_edge_m, x, y, nx, ny)) {
          e[x] = 255;
          edges.at<uint8_t>(ny, nx) = 255;
        }
      }
    }
  }
  return edges;
}

cv::Mat MorphDisc(const cv::Mat& mask, int radius) {
  if (radius == 0) return mask;
  const int r = std::abs(radius);
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat out;
  if (radius > 0) {
    cv::dilate(mask, out, disc);
  } else {
    cv::erode(mask, out, disc);
  }
  return out;
}

cv::Mat DiscontinuityMask(const MeshView& view, const ConnectedParts& connected, double depth_edge_m, int radius) {
  if (radius <= 0) return cv::Mat::zeros(view.height, view.width, CV_8UC1);
  return MorphDisc(OcclusionEdges(view, connected, depth_edge_m), radius);
}

int DeghostRadius(int paper_px, int source_width) {
  if (paper_px <= 0) return 0;
  return std::max(1, static_cast<int>(std::lround(paper_px * source_width / 1296.0)));
}

cv::Mat ErodedSourceMask(const cv::Mat& mask, int mask_erode_px) {
  return MorphDisc(mask, -DeghostRadius(mask_erode_px, mask.cols));
}

std::vector<std::vector<int>> ConstraintVertices(const Actor& actor, int per_part) {
  std::vector<std::vector<int>> by_part(kNumBodyParts);
  for (int i = 0; i < static_cast<int>(actor.vertex_parts.size()); ++i) {
    if (actor.vertex_parts[i] < kNumBodyParts) by_part[actor.vertex_parts[i]].push_back(i);
  }
  std::vector<std::vector<int>> out(kNumBodyParts);
  for (int k = 0; k < kNumBodyParts; ++k) {
    const std::vector<int>& verts = by_part[k];
    if (verts.empty()) continue;
    std::vector<float> dist(verts.size(), std::numeric_limits<float>::infinity());
    // Start at the vertex farthest from the part's centroid (deterministic).
    Vec3f centroid = Vec3f::Zero();
    for (int v : verts) centroid += actor.mesh.positions[v];
    centroid /= static_cast<float>(verts.size());
    size_t next = 0;
    float best = -1;
    for (size_t i = 0; i < verts.size(); ++i) {
      const float d = (actor.mesh.positions[verts[i]] - centroid).squaredNorm();
      if (d > best) best = d, next = i;
    }
    const int count = std::min<int>(per_part, static_cast<int>(verts.size()));
    for (int s = 0; s < count; ++s) {
      out[k].push_back(verts[next]);
      const Vec3f& p = actor.mesh.positions[verts[next]];
      float far = -1;
      size_t far_i = 0;
      for (size_t i = 0; i < verts.size(); ++i) {
        dist[i] = std::min(dist[i], (actor.mesh.positions[verts[i]] - p).squaredNorm());
        if (dist[i] > far) far = dist[i], far_i = i;
      }
      next = far_i;
    }
  }
  return out;
}

}  // namespace vbc::synthesis
