#include "vbc/tracking/flow_targets.h"

#include <cmath>

#include <opencv2/video/tracking.hpp>

#include "vbc/raster/rasterizer.h"
#include "vbc/tracking/visibility.h"
#include "vbc/util/parallel.h"

namespace vbc {

std::vector<PointTarget> FlowTargets(const FrameTracker& tracker, const Pose& previous_pose,
                                     const FrameObservation& previous,
                                     const FrameObservation& current) {
  const int per_camera = tracker.options().flow_points_per_camera;
  if (per_camera <= 0) return {};
  const Actor& actor = tracker.actor();
  const std::vector<Camera>& cameras = tracker.cameras();
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, previous_pose), &positions, nullptr);
  const int num_cameras = static_cast<int>(cameras.size());
  std::vector<std::vector<PointTarget>> per(num_cameras);
  ParallelFor(num_cameras, [&](int64_t c) {
    if (previous.gray.size() <= static_cast<size_t>(c) || current.gray.size() <= static_cast<size_t>(c)) return;
    const cv::Mat& a = previous.gray[c];
    const cv::Mat& b = current.gray[c];
    if (a.empty() || b.empty() || previous.masks[c].empty() || current.masks[c].empty()) return;
    const Camera& camera = cameras[c];
    const RasterBuffers buffers = RasterizeDepth(camera, positions, actor.mesh.faces);
    // Visible sample vertices well inside the previous mask (outlines mix actor and background).
    std::vector<int> vertices;
    std::vector<cv::Point2f> from;
    for (int v : tracker.sample_vertices()) {
      Vec2d pixel;
      int x = 0, y = 0;
      if (!VisibleInBuffers(camera, buffers, positions[v], &pixel, &x, &y)) continue;
      if (previous.masks[c].signed_distance.at<float>(y, x) > -3) continue;
      vertices.push_back(v);
      from.emplace_back(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
    }
    if (from.empty()) return;
    // Spread over the visible points.
    if (static_cast<int>(from.size()) > per_camera) {
      std::vector<int> keep_v;
      std::vector<cv::Point2f> keep_p;
      const double step = static_cast<double>(from.size()) / per_camera;
      for (int i = 0; i < per_camera; ++i) {
        const size_t k = static_cast<size_t>(i * step);
        keep_v.push_back(vertices[k]);
        keep_p.push_back(from[k]);
      }
      vertices.swap(keep_v);
      from.swap(keep_p);
    }
    std::vector<cv::Point2f> to, back;
    std::vector<uchar> status, status_back;
    std::vector<float> error;
    const cv::Size window(15, 15);
    cv::calcOpticalFlowPyrLK(a, b, from, to, status, error, window, 3);
    cv::calcOpticalFlowPyrLK(b, a, to, back, status_back, error, window, 3);
    for (size_t i = 0; i < from.size(); ++i) {
      if (!status[i] || !status_back[i]) continue;
      const double fb = std::hypot(back[i].x - from[i].x, back[i].y - from[i].y);
      if (fb > 0.7) continue;
      const int x = static_cast<int>(std::lround(to[i].x)), y = static_cast<int>(std::lround(to[i].y));
      if (x < 0 || y < 0 || x >= b.cols || y >= b.rows) continue;
      if (current.masks[c].outside.at<float>(y, x) > 0) continue;  // flowed off the actor
      per[c].push_back({static_cast<int>(c), false, vertices[i], Vec2d(to[i].x, to[i].y), 1.0});
    }
  });
  std::vector<PointTarget> targets;
  for (const auto& p : per) targets.insert(targets.end(), p.begin(), p.end());
  return targets;
}

}  // namespace vbc
