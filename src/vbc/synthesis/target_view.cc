#include "vbc/synthesis/target_view.h"

#include <cmath>
#include <deque>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace vbc::synthesis {

TargetView PrepareTarget(const SynthContext& ctx, int t) {
  const SynthOptions& o = ctx.options;
  TargetView tv;
  const QueryFrame& q = ctx.query_frames[t];
  tv.view = RenderMesh(*ctx.actor, q.pose, q.camera, 2, true, &ctx.closed_faces);
  tv.view.irradiance = ctx.relighter.VertexIrradiance(tv.view);
  const int w = tv.view.width, h = tv.view.height;
  tv.silhouette = cv::Mat::zeros(h, w, CV_8UC1);
  tv.coverage = cv::Mat(h, w, CV_8UC1, tv.view.buffers.coverage.data()).clone();
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (tv.view.Label(x, y) != kNone && tv.coverage.at<uint8_t>(y, x) >= 128) tv.silhouette.at<uint8_t>(y, x) = 255;
    }
  }
  // Labels extended outside the silhouette by nearest-label propagation (alpha band).
  tv.ext_label = cv::Mat(h, w, CV_8UC1, cv::Scalar(kNone));
  std::deque<std::pair<int, int>> queue;
  cv::Mat dist(h, w, CV_32SC1, cv::Scalar(std::numeric_limits<int>::max()));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const uint8_t l = tv.view.Label(x, y);
      if (l != kNone) {
        tv.ext_label.at<uint8_t>(y, x) = l;
        dist.at<int>(y, x) = 0;
        queue.push_back({x, y});
      }
    }
  }
  const int band = o.alpha.band_px + 1;
  while (!queue.empty()) {
    const auto [x, y] = queue.front();
    queue.pop_front();
    const int d = dist.at<int>(y, x);
    if (d >= band) continue;
    for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
      const int nx = x + dx, ny = y + dy;
      if (nx < 0 || ny < 0 || nx >= w || ny >= h || dist.at<int>(ny, nx) <= d + 1) continue;
      dist.at<int>(ny, nx) = d + 1;
      tv.ext_label.at<uint8_t>(ny, nx) = tv.ext_label.at<uint8_t>(y, x);
      queue.push_back({nx, ny});
    }
  }
  tv.box = cv::boundingRect(tv.ext_label != kNone);
  // Boundary band between connected parts (not across occlusion edges): for each pixel the part
  // on the other side of the nearest such boundary and the distance to it.
  tv.band_other = cv::Mat(h, w, CV_8UC1, cv::Scalar(kNone));
  tv.band_dist = cv::Mat(h, w, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const int B = o.warp.boundary_blend_px;
  if (B > 0) {
    struct Seed { int x, y; uint8_t a, b; };
    std::vector<Seed> seeds;
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const uint8_t a = tv.view.Label(x, y);
        if (a == kNone) continue;
        for (const auto& [dx, dy] : {std::pair{1, 0}, std::pair{0, 1}}) {
          const int nx = x + dx, ny = y + dy;
          if (nx >= w || ny >= h) continue;
          const uint8_t b = tv.view.Label(nx, ny);
          if (b == kNone || b == a || !ctx.connected[a][b]) continue;
          if (std::abs(tv.view.Depth(nx, ny) - tv.view.Depth(x, y)) > o.sources.depth_edge_m) continue;
          seeds.push_back({x, y, a, b});
          seeds.push_back({nx, ny, b, a});
        }
      }
    }
    // Brute force over the band around each seed (bands are a few pixels wide).
    for (const Seed& s : seeds) {
      for (int y = std::max(0, s.y - B); y <= std::min(h - 1, s.y + B); ++y) {
        for (int x = std::max(0, s.x - B); x <= std::min(w - 1, s.x + B); ++x) {
          const uint8_t l = tv.ext_label.at<uint8_t>(y, x);
          uint8_t other;
          if (l == s.a) other = s.b;
          else if (l == s.b) other = s.a;
          else continue;
          // Distance to the boundary between the seed pixel and its neighbour (half a pixel).
          const float d = std::hypot(static_cast<float>(x - s.x), static_cast<float>(y - s.y)) + (l == s.a ? 0.5f : -0.5f);
          float& best = tv.band_dist.at<float>(y, x);
          const float dd = std::max(0.0f, d);
          if (dd < best && dd <= B) {
            best = dd;
            tv.band_other.at<uint8_t>(y, x) = other;
          }
        }
      }
    }
  }
  // Constraint vertices: projection and visibility.
  tv.vertex_pixel.assign(ctx.actor->mesh.num_vertices(), Vec2d::Zero());
  tv.vertex_visible.assign(ctx.actor->mesh.num_vertices(), 0);
  for (const std::vector<int>& part : ctx.constraints) {
    for (int v : part) tv.vertex_visible[v] = VisibleVertex(tv.view, *ctx.actor, v, &tv.vertex_pixel[v]);
  }
  return tv;
}

}  // namespace vbc::synthesis
