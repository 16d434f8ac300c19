#include "vbc/synthesis/part_warp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "vbc/synthesis/mls.h"

namespace vbc::synthesis {

namespace {

// Whether the target's surface point at pixel (x, y) is visible in the source and projects within
// `tolerance` pixels of `src`, where the warp samples. Pixels outside the query mesh pass.
bool SurfaceSeen(const SynthContext& ctx, const TargetView& tv, const SourceView& sv, int x, int y, const cv::Vec2f& src,
                 double tolerance) {
  const int i = y * tv.view.width + x;
  const int f = tv.view.buffers.face_id[i];
  if (f < 0) return true;
  const Vec2f& b = tv.view.buffers.barycentrics[i];
  const Vec3i& face = ctx.actor->mesh.faces[f];
  const Vec3f p = (1 - b.x() - b.y()) * sv.view.positions[face[0]] + b.x() * sv.view.positions[face[1]] +
                  b.y() * sv.view.positions[face[2]];
  // Undistorted, as the rasterizer and the warp's constraints (VisibleVertex) project.
  const Vec3d pc = sv.view.camera.cam_from_world * p.cast<double>();
  const double z = pc.z();
  if (!(z > 1e-9)) return false;
  const Vec2d e = sv.view.camera.ProjectUndistortedCam(pc);
  if (std::abs(e.x() - src[0]) > tolerance || std::abs(e.y() - src[1]) > tolerance) return false;
  const int ex = static_cast<int>(std::lround(e.x())), ey = static_cast<int>(std::lround(e.y()));
  if (ex < 0 || ey < 0 || ex >= sv.view.width || ey >= sv.view.height) return false;
  return z <= sv.view.Depth(ex, ey) + ctx.options.warp.surface_depth_m;
}

// Per part, the bounding box of its domain: the part's pixels plus the band pixels of
// connected neighbours. Maps are computed over that box only.
std::array<cv::Rect, kNumBodyParts> PartBoxes(const TargetView& tv, const cv::Mat& want) {
  const int w = tv.view.width, h = tv.view.height;
  std::array<cv::Rect, kNumBodyParts> boxes;
  std::array<int, kNumBodyParts> x0, y0, x1, y1;
  x0.fill(w), y0.fill(h), x1.fill(-1), y1.fill(-1);
  auto grow = [&](int k, int x, int y) {
    x0[k] = std::min(x0[k], x), x1[k] = std::max(x1[k], x);
    y0[k] = std::min(y0[k], y), y1[k] = std::max(y1[k], y);
  };
  for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
    const uint8_t* wa = want.ptr<uint8_t>(y);
    const uint8_t* el = tv.ext_label.ptr<uint8_t>(y);
    const uint8_t* bo = tv.band_other.ptr<uint8_t>(y);
    for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
      if (!wa[x] || el[x] == kNone) continue;
      grow(el[x], x, y);
      if (bo[x] != kNone) grow(bo[x], x, y);
    }
  }
  for (int k = 0; k < kNumBodyParts; ++k) {
    if (x1[k] >= 0) boxes[k] = cv::Rect(x0[k], y0[k], x1[k] - x0[k] + 1, y1[k] - y0[k] + 1);
  }
  return boxes;
}

}  // namespace

WarpOut Warp(const SynthContext& ctx, const TargetView& tv, const SourceView& sv, const cv::Mat& want) {
  const SynthOptions& o = ctx.options;
  const int w = tv.view.width, h = tv.view.height;
  WarpOut out;
  out.bgr = cv::Mat::zeros(h, w, CV_8UC3);
  out.valid = cv::Mat::zeros(h, w, CV_8UC1);
  out.alpha = cv::Mat::zeros(h, w, CV_8UC1);
  out.ghost = cv::Mat::zeros(h, w, CV_8UC1);
  const std::array<cv::Rect, kNumBodyParts> boxes = PartBoxes(tv, want);
  // Deformers per part, in box coordinates (p shifted by the box origin; q stays in the source).
  std::array<std::unique_ptr<MlsDeformer>, kNumBodyParts> deformers;
  std::array<cv::Mat, kNumBodyParts> maps;
  for (int k = 0; k < kNumBodyParts; ++k) {
    if (boxes[k].empty()) continue;
    const Vec2d origin(boxes[k].x, boxes[k].y);
    std::vector<Vec2d> p, q;
    for (int v : ctx.constraints[k]) {
      if (!tv.vertex_visible[v]) continue;
      Vec2d qs;
      if (!VisibleVertex(sv.view, *ctx.actor, v, &qs)) continue;
      p.push_back(tv.vertex_pixel[v] - origin);
      q.push_back(qs);
    }
    if (p.size() < 3) continue;
    deformers[k] = std::make_unique<MlsDeformer>(o.warp.mls, std::move(p), std::move(q));
    const cv::Rect& r = boxes[k];
    cv::Mat domain = cv::Mat::zeros(r.size(), CV_8UC1), exact = cv::Mat::zeros(r.size(), CV_8UC1);
    for (int y = 0; y < r.height; ++y) {
      const uint8_t* wa = want.ptr<uint8_t>(r.y + y) + r.x;
      const uint8_t* el = tv.ext_label.ptr<uint8_t>(r.y + y) + r.x;
      const uint8_t* bo = tv.band_other.ptr<uint8_t>(r.y + y) + r.x;
      uint8_t* d = domain.ptr<uint8_t>(y);
      uint8_t* e = exact.ptr<uint8_t>(y);
      for (int x = 0; x < r.width; ++x) {
        if (!wa[x]) continue;
        if (el[x] == k) {
          d[x] = 255;
          if (bo[x] != kNone) e[x] = 255;
        } else if (bo[x] == k && el[x] != kNone) {
          d[x] = 255, e[x] = 255;
        }
      }
    }
    MlsBackwardMap(*deformers[k], r.size(), domain, exact, &maps[k]);
  }
  auto map_at = [&](int k, int x, int y) {
    return maps[k].at<cv::Vec2f>(y - boxes[k].y, x - boxes[k].x);
  };
  const float B = static_cast<float>(std::max(1, o.warp.boundary_blend_px));
  const double surface_tol = o.warp.surface_px == 0 ? 0 : std::max(1.0, o.warp.surface_px * sv.view.width / 1296.0);
  for (int y = tv.box.y; y < tv.box.y + tv.box.height; ++y) {
    const uint8_t* wa = want.ptr<uint8_t>(y);
    const uint8_t* el = tv.ext_label.ptr<uint8_t>(y);
    const uint8_t* bo = tv.band_other.ptr<uint8_t>(y);
    const float* bd = tv.band_dist.ptr<float>(y);
    for (int x = tv.box.x; x < tv.box.x + tv.box.width; ++x) {
      if (!wa[x] || el[x] == kNone) continue;
      const int k = el[x];
      if (!deformers[k] || maps[k].empty()) continue;
      cv::Vec2f src = map_at(k, x, y);
      const int j = bo[x];
      const bool blend = j != kNone && deformers[j] && !maps[j].empty();
      if (blend) {
        const float own = 0.5f + 0.5f * std::min(1.0f, bd[x] / B);
        const cv::Vec2f other = map_at(j, x, y);
        if (other[0] >= 0) src = own * src + (1 - own) * other;
      }
      if (src[0] < 0 || src[1] < 0 || src[0] > sv.view.width - 1 || src[1] > sv.view.height - 1) continue;
      const int sx = static_cast<int>(std::lround(src[0])), sy = static_cast<int>(std::lround(src[1]));
      const uint8_t sl = sv.view.Label(sx, sy);
      const bool own_part = sl == k || (j != kNone && sl == j);
      // Outside the query mesh's silhouette (the alpha band) the actor shows only what the mesh
      // lacks: source pixels of the mask beyond the source mesh (hair, loose cloth). A sample of
      // the source mesh there is surface the query's coverage already accounts for; it gives
      // colour to the silhouette's partly covered pixels, not alpha.
      const bool outside = tv.silhouette.at<uint8_t>(y, x) == 0;
      const bool beyond = outside && sl == kNone;
      if (!own_part && !beyond) continue;  // another part (or background) there
      if (sv.ghost.at<uint8_t>(sy, sx)) {
        ++out.ghost_pixels;
        out.ghost.at<uint8_t>(y, x) = 255;
        continue;
      }
      if (sv.mask.at<uint8_t>(sy, sx) == 0) continue;
      if (surface_tol > 0 && !SurfaceSeen(ctx, tv, sv, x, y, src, surface_tol)) {
        ++out.hidden_pixels;
        continue;
      }
      out.bgr.at<cv::Vec3b>(y, x) = SampleBilinear(sv.image, src[0], src[1]);
      if (ctx.relighter.enabled()) {
        const int f = tv.view.buffers.face_id[y * w + x];
        if (f >= 0) out.bgr.at<cv::Vec3b>(y, x) = ApplyGain(out.bgr.at<cv::Vec3b>(y, x), ctx.relighter.GainAt(tv.view, sv.view.irradiance, sv.camera, x, y));
      }
      out.alpha.at<uint8_t>(y, x) =
          outside && !beyond ? 0 : cv::saturate_cast<uint8_t>(SampleBilinear1(sv.mask, src[0], src[1]));
      out.valid.at<uint8_t>(y, x) = 255;
    }
  }
  return out;
}

}  // namespace vbc::synthesis
