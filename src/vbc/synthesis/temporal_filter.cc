#include "vbc/synthesis/temporal_filter.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/nearest_pixel.h"
#include "vbc/util/exception.h"

namespace vbc {

void TemporalFilterOptions::Check() const {
  if (radius < 0 || radius > 60) VBC_THROW_INPUT("temporal filter radius {} must be in [0, 60] frames", radius);
  if (!(sigma_frames > 0)) VBC_THROW_INPUT("temporal filter sigma_frames {} must be > 0", sigma_frames);
  if (!(sigma_color > 0)) VBC_THROW_INPUT("temporal filter sigma_color {} must be > 0", sigma_color);
  if (dense_radius < 0) VBC_THROW_INPUT("temporal filter dense_radius {} must be >= 0", dense_radius);
  if (!(depth_tolerance_m > 0)) VBC_THROW_INPUT("temporal filter depth_tolerance_m {} must be > 0", depth_tolerance_m);
  if (num_frames < 0) VBC_THROW_INPUT("temporal filter num_frames {} must be >= 0", num_frames);
  if (!(detail_px >= 0 && detail_px <= 16)) VBC_THROW_INPUT("temporal filter detail_px {} must be in [0, 16]", detail_px);
}

double TemporalFilterOptions::TapWeight(int t, int s) const {
  const int k = std::abs(s - t);
  if (k == 0) return 1;
  int lo = t - radius, hi = t + radius;
  if (num_frames > 0 && shift_at_ends) {
    if (lo < 0) hi = std::min(num_frames - 1, hi - lo), lo = 0;
    if (hi > num_frames - 1) lo = std::max(0, lo - (hi - (num_frames - 1))), hi = num_frames - 1;
  }
  if (s < lo || s > hi) return 0;
  const double w = std::exp(-0.5 * k * k / (sigma_frames * sigma_frames));
  if (k <= dense_radius) return w;
  return s % 2 == 0 ? 2 * w : 0;
}

Json TemporalFilterOptions::ToJson() const {
  return {{"radius", radius},
          {"dense_radius", dense_radius},
          {"sigma_frames", sigma_frames},
          {"sigma_color", sigma_color},
          {"depth_tolerance_m", depth_tolerance_m},
          {"shift_at_ends", shift_at_ends},
          {"detail_px", detail_px}};
}

TargetSurface MakeTargetSurface(const Camera& camera, const std::vector<Vec3f>& world_positions,
                                RasterBuffers* buffers, const std::vector<Vec3f>* irradiance) {
  TargetSurface s;
  if (irradiance) s.irradiance = *irradiance;
  s.camera = camera;
  s.width = buffers->width;
  s.height = buffers->height;
  const Eigen::Matrix3f rotation = camera.cam_from_world.linear().cast<float>();
  const Eigen::Vector3f translation = camera.cam_from_world.translation().cast<float>();
  s.cam_positions.reserve(world_positions.size());
  for (const Vec3f& p : world_positions) s.cam_positions.push_back(rotation * p + translation);
  s.depth = std::move(buffers->depth);
  s.face_id = std::move(buffers->face_id);
  s.barycentrics = std::move(buffers->barycentrics);
  return s;
}

namespace {
// The surface's irradiance at barycentrics (b0, bc) of facet `f`.
Vec3f IrradianceAt(const TargetSurface& s, const Vec3i& f, float b0, const Vec2f& bc) {
  const std::vector<Vec3f>& e = s.irradiance;
  return b0 * e[f[0]] + bc.x() * e[f[1]] + bc.y() * e[f[2]];
}

void CheckInput(const FilterInput& in, const cv::Mat& like) {
  VBC_CHECK(in.bgr != nullptr && in.alpha != nullptr && in.surface != nullptr);
  VBC_CHECK(in.bgr->type() == CV_8UC3 && in.alpha->type() == CV_8UC1);
  VBC_CHECK(in.bgr->size() == like.size() && in.alpha->size() == like.size());
  if (in.backdrop) VBC_CHECK(in.backdrop->type() == CV_8UC3 && in.backdrop->size() == like.size());
  const TargetSurface& s = *in.surface;
  VBC_CHECK(s.width == like.cols && s.height == like.rows);
  const size_t n = static_cast<size_t>(s.width) * s.height;
  VBC_CHECK(s.depth.size() == n && s.face_id.size() == n && s.barycentrics.size() == n);
  VBC_CHECK(s.irradiance.empty() || s.irradiance.size() == s.cam_positions.size());
}

}  // namespace

cv::Mat FilterAlongSurface(const TemporalFilterOptions& options, const std::vector<Vec3i>& faces,
                           const FilterInput& center, const std::vector<FilterInput>& window,
                           int* filtered_pixels, float max_gain) {
  VBC_CHECK(center.bgr != nullptr);
  const cv::Mat& image = *center.bgr;
  CheckInput(center, image);
  cv::Mat out = image.clone();
  if (filtered_pixels) *filtered_pixels = 0;
  const int w = image.cols, h = image.rows;

  // The neighbours that are taps, with their temporal weights.
  struct Neighbour {
    const FilterInput* in;
    float weight;
    float fx, fy, cx, cy;
  };
  std::vector<Neighbour> neighbours;
  for (const FilterInput& in : window) {
    const double weight = options.TapWeight(center.t, in.t);
    if (in.t == center.t || weight == 0) continue;
    CheckInput(in, image);
    VBC_CHECK(in.surface->cam_positions.size() == center.surface->cam_positions.size());
    const Camera& cam = in.surface->camera;
    neighbours.push_back({&in, static_cast<float>(weight), static_cast<float>(cam.fx), static_cast<float>(cam.fy),
                          static_cast<float>(cam.cx), static_cast<float>(cam.cy)});
  }
  if (neighbours.empty()) return out;

  // The colour gate exp(-d^2 / (2 sigma^2)) tabulated over the mean squared channel difference
  // d^2 in [0, 255^2], in steps of 16 (at most 0.1% off for the default sigma).
  constexpr int kGateStep = 16, kGateSize = 255 * 255 / kGateStep + 2;
  std::vector<float> gate_table(kGateSize);
  for (int i = 0; i < kGateSize; ++i) {
    gate_table[i] = static_cast<float>(std::exp(-(i * kGateStep) / (2.0 * options.sigma_color * options.sigma_color)));
  }

  const TargetSurface& surface = *center.surface;
  const float tolerance = static_cast<float>(options.depth_tolerance_m);
  // Actor pixels just outside the query mesh's silhouette (the alpha band of the warped source
  // masks) follow the surface point of the nearest silhouette pixel, offset as they are from it
  // (sample actor, Boxing orbit: tDE 8.81 -> 8.63, +0.19 dB).
  constexpr float kMaxOutsidePx = 8;
  // CV_32SC2 over `box`: (x, y) of the nearest covered pixel, for alpha > 0 outside it, else -1.
  // Only the actor's box (with a margin beyond kMaxOutsidePx) matters: pixels outside it are
  // skipped, and a covered pixel further out is too far to be followed.
  const cv::Rect box = (cv::boundingRect(*center.alpha) + cv::Size(32, 32) - cv::Point(16, 16)) & cv::Rect(0, 0, w, h);
  cv::Mat nearest;
  if (!box.empty()) {
    cv::Mat covered(box.size(), CV_8UC1);
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        covered.at<uint8_t>(y, x) = surface.face_id[(box.y + y) * w + box.x + x] >= 0 ? 255 : 0;
      }
    }
    cv::Mat dist;
    nearest = NearestSourcePixel(covered, &dist);
    // Only outside the silhouette, where the actor shows, and near enough.
    for (int y = 0; y < box.height; ++y) {
      for (int x = 0; x < box.width; ++x) {
        cv::Vec2i& p = nearest.at<cv::Vec2i>(y, x);
        if (covered.at<uint8_t>(y, x) || center.alpha->at<uint8_t>(box.y + y, box.x + x) == 0 ||
            dist.at<float>(y, x) > kMaxOutsidePx || p[0] < 0) {
          p = cv::Vec2i(-1, -1);
        } else {
          p += cv::Vec2i(box.x, box.y);
        }
      }
    }
  }
  // Rim pixels covered less than this are copied: their actor colour is too uncertain to recover.
  constexpr int kMinRimAlpha = 32;
  // A neighbour's partly covered sample is a tap where the actor covers at least this share of it.
  constexpr float kMinTapCoverage = 0.5f;

  // The pixels to filter, in raster order, with what their taps are compared with and added to.
  // The neighbours are the outer loop below, so each neighbour's images are read in raster order
  // too (pixel-major order read ~19 frames' buffers at once and was bound by cache misses); each
  // pixel still adds its taps in the neighbours' order, so the sums are the same.
  struct Pixel {
    int x, y;           // the pixel
    int dx, dy;         // its offset from the pixel whose surface point it follows
    Vec3i f;            // that point's facet and barycentrics
    float b0;
    Vec2f bc;
    bool partial;       // a partly covered rim pixel (actor colour unmixed, composited again)
    bool relight;       // taps relit to irradiance_c
    bool any = false;   // at least one tap
    uint8_t alpha;
    cv::Vec3f c0, back, sum;
    float weight_sum = 1.0f;
    Vec3f irradiance_c;
  };
  std::vector<Pixel> pixels;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uint8_t* alpha = center.alpha->ptr<uint8_t>(y);
    const cv::Vec3b* own = image.ptr<cv::Vec3b>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (alpha[x] == 0) continue;
      int sx = x, sy = y;  // the pixel whose surface point this one follows
      if (surface.face_id[y * w + x] < 0) {
        const cv::Vec2i p = nearest.at<cv::Vec2i>(y - box.y, x - box.x);
        if (p[0] < 0) continue;
        sx = p[0], sy = p[1];
      }
      const bool inside = sx == x && sy == y;
      const int idx = sy * w + sx;
      Pixel px;
      px.x = x, px.y = y, px.dx = x - sx, px.dy = y - sy;
      px.f = faces[surface.face_id[idx]];
      px.bc = surface.barycentrics[idx];
      px.b0 = 1.0f - px.bc.x() - px.bc.y();
      px.alpha = alpha[x];
      px.c0 = cv::Vec3f(own[x][0], own[x][1], own[x][2]);
      // A partly covered pixel of the silhouette's rim: its actor colour (the composite without
      // the backdrop's share) is averaged with the neighbours' opaque colour there and composited
      // again with this pixel's coverage, which averaging composites would lose (the rim would
      // darken or lighten toward the actor's colour).
      const float a = alpha[x] / 255.0f;
      px.partial = inside && alpha[x] < 255 && center.backdrop != nullptr;
      px.back = cv::Vec3f(0, 0, 0);
      if (px.partial) {
        if (alpha[x] < kMinRimAlpha) continue;
        const cv::Vec3b b = center.backdrop->at<cv::Vec3b>(y, x);
        px.back = cv::Vec3f(b[0], b[1], b[2]);
        for (int k = 0; k < 3; ++k) px.c0[k] = std::clamp((px.c0[k] - (1 - a) * px.back[k]) / a, 0.0f, 255.0f);
      }
      px.sum = px.c0;
      // With irradiances, taps are relit from their pose to the centre's (inside only).
      px.relight = inside && !surface.irradiance.empty();
      px.irradiance_c = px.relight ? IrradianceAt(surface, px.f, px.b0, px.bc) : Vec3f::Zero();
      pixels.push_back(px);
    }
  }

  for (const Neighbour& n : neighbours) {
    const std::vector<Vec3f>& p = n.in->surface->cam_positions;
    const std::vector<float>& depth = n.in->surface->depth;
    const bool relight_n = !n.in->surface->irradiance.empty();
    for (Pixel& px : pixels) {
      const bool inside = px.dx == 0 && px.dy == 0;
      // The pixel's surface point on the neighbour's mesh, in the neighbour's camera.
      const Vec3i& f = px.f;
      const float b0 = px.b0;
      const Vec2f& bc = px.bc;
      const Eigen::Vector3f pc = b0 * p[f[0]] + bc.x() * p[f[1]] + bc.y() * p[f[2]];
      if (!(pc.z() > 1e-3f)) continue;
      const float su = n.fx * pc.x() / pc.z() + n.cx, sv = n.fy * pc.y() / pc.z() + n.cy;
      if (!(su >= 0 && sv >= 0 && su <= w - 1 && sv <= h - 1)) continue;
      const int xi = static_cast<int>(su + 0.5f), yi = static_cast<int>(sv + 0.5f);
      if (std::abs(depth[yi * w + xi] - pc.z()) > tolerance) continue;  // hidden there
      const float u = su + px.dx, v = sv + px.dy;
      if (!(u >= 0 && v >= 0 && u <= w - 1 && v <= h - 1)) continue;
      // Inside the silhouette the neighbour must show the actor there. With both backdrops its
      // actor colour is recovered from a partly covered sample below; without, the neighbour
      // must be at least as opaque as this pixel (a partly covered sample would dilute it with
      // background; fully opaque for a rim pixel, whose actor colour is averaged). Outside, its
      // background is what it shows (no spill is a sample too).
      const bool unmix = inside && center.backdrop != nullptr && n.in->backdrop != nullptr;
      if (inside && !unmix && n.in->alpha->at<uint8_t>(yi, xi) < (px.partial ? 255 : px.alpha)) continue;
      // Bilinear sample of the neighbour's composite.
      const int x0 = std::min(static_cast<int>(u), w - 2), y0 = std::min(static_cast<int>(v), h - 2);
      const float ax = u - x0, ay = v - y0;
      const float w00 = (1 - ax) * (1 - ay), w01 = ax * (1 - ay), w10 = (1 - ax) * ay, w11 = ax * ay;
      const cv::Vec3b* r0 = n.in->bgr->ptr<cv::Vec3b>(y0);
      const cv::Vec3b* r1 = n.in->bgr->ptr<cv::Vec3b>(y0 + 1);
      cv::Vec3f c;
      for (int k = 0; k < 3; ++k) c[k] = w00 * r0[x0][k] + w01 * r0[x0 + 1][k] + w10 * r1[x0][k] + w11 * r1[x0 + 1][k];
      if (unmix) {
        // The actor colour of a partly covered sample: the composite without the backdrop's
        // share, where the actor covers at least half of it. Taps at the neighbour's own rim
        // then count (all four results setups: tDE 0.8-2% lower, PSNR +0.01 to +0.06 dB).
        const uint8_t* a0 = n.in->alpha->ptr<uint8_t>(y0);
        const uint8_t* a1 = n.in->alpha->ptr<uint8_t>(y0 + 1);
        const float an = (w00 * a0[x0] + w01 * a0[x0 + 1] + w10 * a1[x0] + w11 * a1[x0 + 1]) / 255.0f;
        if (an < kMinTapCoverage) continue;
        if (an < 1) {
          const cv::Vec3b* b0r = n.in->backdrop->ptr<cv::Vec3b>(y0);
          const cv::Vec3b* b1r = n.in->backdrop->ptr<cv::Vec3b>(y0 + 1);
          for (int k = 0; k < 3; ++k) {
            const float bk = w00 * b0r[x0][k] + w01 * b0r[x0 + 1][k] + w10 * b1r[x0][k] + w11 * b1r[x0 + 1][k];
            c[k] = std::clamp((c[k] - (1 - an) * bk) / an, 0.0f, 255.0f);
          }
        }
      }
      if (px.relight && relight_n) {
        const Vec3f g = px.irradiance_c.cwiseQuotient(IrradianceAt(*n.in->surface, f, b0, bc).cwiseMax(Vec3f::Constant(1e-6f)));
        // Gains within 0.5% of 1 (the point turned little) change a colour by at most a level.
        if ((g - Vec3f::Ones()).cwiseAbs().maxCoeff() > 0.005f)
          c = ApplyGain(c, g.cwiseMax(Vec3f::Constant(1 / max_gain)).cwiseMin(Vec3f::Constant(max_gain)));
      }
      const cv::Vec3f d = c - px.c0;
      const float wgt = n.weight * gate_table[static_cast<int>(d.dot(d) / 3.0f) / kGateStep];
      px.sum += wgt * c;
      px.weight_sum += wgt;
      px.any = true;
    }
  }

  int filtered = 0;
  for (const Pixel& px : pixels) {
    if (!px.any) continue;
    ++filtered;
    const float a = px.alpha / 255.0f;
    cv::Vec3b& dst = out.at<cv::Vec3b>(px.y, px.x);
    for (int k = 0; k < 3; ++k) {
      const float v = px.sum[k] / px.weight_sum;
      dst[k] = cv::saturate_cast<uint8_t>(px.partial ? a * v + (1 - a) * px.back[k] : v);
    }
  }
  if (filtered_pixels) *filtered_pixels = filtered;
  return out;
}

}  // namespace vbc
