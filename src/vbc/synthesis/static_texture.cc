#include "vbc/synthesis/static_texture.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "vbc/synthesis/medoid.h"
#include "vbc/synthesis/nearest_pixel.h"
#include "vbc/util/exception.h"

namespace vbc::synthesis {

StaticTexture::StaticTexture(const SynthContext& ctx, const SequenceInfo& first) {
  const SynthOptions& o = ctx.options;
  const std::optional<FramePose> pose = ctx.database->LoadFramePose(first.id, 0, PoseKind::kTracked);
  if (!pose) throw InputError(ctx.database->folder().string(), "", "the first frame has no tracked pose");
  const int num_faces = ctx.actor->mesh.num_faces();
  std::vector<int> best_count(num_faces, 0);
  // Facets smaller than a pixel (fingertips, at 648x486) own no pixel centre in any camera. They
  // take the camera that sees their centroid (on its z-buffer) most frontally; before, their
  // pixels were inpainted from the surroundings, which drew in the black outside the silhouette.
  std::vector<float> best_cosine(num_faces, 0.0f);
  std::vector<int> frontal_camera(num_faces, -1);
  const int num_cameras = ctx.database->NumCameras();
  std::vector<int> counts(static_cast<size_t>(num_faces) * num_cameras, 0);
  for (int c = 0; c < num_cameras; ++c) {
    const MeshView view = RenderMesh(*ctx.actor, pose->pose, ctx.cameras[c], 1, false, &ctx.closed_faces);
    if (c == 0) {
      positions_ = view.positions;
      irradiance_ = ctx.relighter.VertexIrradiance(view);
    }
    // Pixel centres near the view's depth and part-label discontinuities (deghosting's band) count
    // a quarter: with the tracking error the real arm in the image may lie over the torso facets
    // beside it (131_01: skin-coloured dots on the shirt; static +0.18 dB, full +0.06 dB). Not
    // counting them at all cost full 0.04-0.05 dB on three of the four results setups. Sampling
    // (RenderStatic) takes a band pixel only where no camera sees the point outside its band.
    const cv::Mat edges = OcclusionEdges(view, ctx.connected, o.sources.depth_edge_m);
    const cv::Mat ghost = o.sources.deghost_px > 0 ? MorphDisc(edges, DeghostRadius(o.sources.deghost_px, view.width))
                                                 : cv::Mat::zeros(view.height, view.width, CV_8UC1);
    constexpr int kClean = 4, kNearEdge = 1;
    // Only pixels inside the view's mask, eroded as the warps erode it, count and are sampled:
    // the silhouette's rim mixes the actor with the studio's backdrop (131_01, static mode:
    // +4 to +8 levels too bright within 1 px of the silhouette).
    const cv::Mat raw_mask = ctx.database->ReadMask(first.id, 0, c);
    if (raw_mask.size() != cv::Size(view.width, view.height)) {
      throw InputError(ctx.database->folder().string(), "",
                       fmt::format("the first frame's mask of camera {} is {}x{}, the camera {}x{}", c, raw_mask.cols,
                                   raw_mask.rows, view.width, view.height));
    }
    const cv::Mat mask = ErodedSourceMask(raw_mask, o.sources.mask_erode_px);
    for (size_t i = 0; i < view.buffers.face_id.size(); ++i) {
      const int id = view.buffers.face_id[i];
      if (id >= 0 && mask.data[i]) counts[static_cast<size_t>(id) * num_cameras + c] += ghost.data[i] ? kNearEdge : kClean;
    }
    masks_.push_back(mask);
    clean_.push_back(mask & ~ghost);
    cv::Mat edge_distance;
    cv::distanceTransform(~MorphDisc(edges, 1), edge_distance, cv::DIST_L2, 3);
    edge_distance_.push_back(edge_distance);
    depth_.push_back(view.buffers.depth);
    const Vec3f eye = view.camera.CenterInWorld().cast<float>();
    for (int f = 0; f < num_faces; ++f) {
      best_count[f] = std::max(best_count[f], counts[static_cast<size_t>(f) * num_cameras + c]);
      if (best_count[f] > 0) continue;
      const Vec3i& face = ctx.actor->mesh.faces[f];
      const Vec3f& a = view.positions[face[0]];
      const Vec3f& b = view.positions[face[1]];
      const Vec3f& d = view.positions[face[2]];
      const Vec3f centroid = (a + b + d) / 3.0f;
      const float cosine = (b - a).cross(d - a).normalized().dot((eye - centroid).normalized());
      if (!(cosine > best_cosine[f]) || !CentroidVisible(view, centroid)) continue;
      best_cosine[f] = cosine;
      frontal_camera[f] = c;
    }
    images_.push_back(ctx.database->ReadImage(first.id, 0, c));
  }
  // Each facet's cameras by how much of it they saw (ties: the lower index), else the frontal one.
  ranks_ = num_cameras;
  ranked_cameras_.assign(counts.size(), -1);
  std::vector<int> order(num_cameras);
  for (int f = 0; f < num_faces; ++f) {
    const int* count = counts.data() + static_cast<size_t>(f) * num_cameras;
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return count[a] > count[b]; });
    int8_t* ranked = ranked_cameras_.data() + static_cast<size_t>(f) * num_cameras;
    int n = 0;
    for (int c : order) {
      if (count[c] > 0) ranked[n++] = static_cast<int8_t>(c);
    }
    if (n == 0 && frontal_camera[f] >= 0) ranked[0] = static_cast<int8_t>(frontal_camera[f]);
  }
}

// F_static for the target: every silhouette pixel's surface point on the first database frame,
// sampled in the cameras that saw its facet (see the constructor) and see the point itself
// inside their eroded mask: the first `f_static.vote` of those outside deghosting's band vote, and
// the sample nearest the others in colour (relit, the medoid) is taken. One camera whose tracking
// error puts the point on other texture (the torso beside an arm, the sleeve's edge) is outvoted
// by two that agree; with fewer than three, the best-ranked camera's. Where every camera has the
// point in the band, the one where it lies furthest from an occlusion edge.
cv::Mat StaticTexture::Render(const SynthContext& ctx, const TargetView& tv, cv::Mat* valid) const {
  const SynthOptions& o = ctx.options;
  const int w = tv.view.width, h = tv.view.height;
  cv::Mat out = cv::Mat::zeros(h, w, CV_8UC3);
  *valid = cv::Mat::zeros(h, w, CV_8UC1);
  cv::Mat missing = cv::Mat::zeros(h, w, CV_8UC1);
  const int votes = o.f_static.vote;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      const int f = tv.view.buffers.face_id[i];
      if (f < 0) continue;
      const Vec2f& b = tv.view.buffers.barycentrics[i];
      const Vec3i& face = ctx.actor->mesh.faces[f];
      const Vec3f p = (1 - b.x() - b.y()) * positions_[face[0]] + b.x() * positions_[face[1]] +
                      b.y() * positions_[face[2]];
      const int8_t* ranked = ranked_cameras_.data() + static_cast<size_t>(f) * ranks_;
      // Where camera `cam` sees the point inside `masks`' mask (not hidden): its image position.
      auto seen = [&](int cam, const std::vector<cv::Mat>& masks, Vec2d* px) {
        const Vec3d pc = ctx.cameras[cam].cam_from_world * p.cast<double>();
        *px = ctx.cameras[cam].ProjectUndistortedCam(pc);
        if (!(px->x() >= 0 && px->y() >= 0 && px->x() <= ctx.cameras[cam].width - 1 && px->y() <= ctx.cameras[cam].height - 1))
          return false;
        const int sx = static_cast<int>(std::lround(px->x())), sy = static_cast<int>(std::lround(px->y()));
        if (!masks[cam].at<uint8_t>(sy, sx)) return false;
        return pc.z() <= depth_[cam][sy * ctx.cameras[cam].width + sx] + o.warp.surface_depth_m;
      };
      const Vec3f e_target = ctx.relighter.enabled() ? InterpolateAt(*ctx.actor, tv.view, tv.view.irradiance, x, y) : Vec3f::Ones();
      const Vec3f e_source = ctx.relighter.enabled() ? InterpolateAt(*ctx.actor, tv.view, irradiance_, x, y) : Vec3f::Ones();
      auto sample = [&](int cam, const Vec2d& px) {
        const cv::Vec3b c = SampleBilinear(images_[cam], static_cast<float>(px.x()), static_cast<float>(px.y()));
        if (!ctx.relighter.enabled()) return c;
        return ApplyGain(c, ctx.relighter.GainOf(e_target, e_source, cam));
      };
      std::array<cv::Vec3b, kMaxStaticVote> colours;
      int n = 0;
      Vec2d px;
      for (int k = 0; k < ranks_ && ranked[k] >= 0 && n < votes; ++k) {
        if (seen(ranked[k], clean_, &px)) colours[n++] = sample(ranked[k], px);
      }
      if (n > 0) {
        out.at<cv::Vec3b>(y, x) = colours[n >= 3 ? MedoidIndex(colours.data(), n) : 0];
        valid->at<uint8_t>(y, x) = 255;
        continue;
      }
      // Every camera that sees it has it near an occlusion edge: the one where it is furthest.
      int c = -1;
      float best_distance = -1;
      Vec2d best_px;
      for (int k = 0; k < ranks_ && ranked[k] >= 0; ++k) {
        if (!seen(ranked[k], masks_, &px)) continue;
        const int sx = static_cast<int>(std::lround(px.x())), sy = static_cast<int>(std::lround(px.y()));
        const float d = edge_distance_[ranked[k]].at<float>(sy, sx);
        if (d > best_distance) best_distance = d, best_px = px, c = ranked[k];
      }
      if (c < 0) {
        missing.at<uint8_t>(y, x) = 255;
        continue;
      }
      out.at<cv::Vec3b>(y, x) = sample(c, best_px);
      valid->at<uint8_t>(y, x) = 255;
    }
  }
  // Facets no camera saw (occluded in every view of the first frame): the colour of the nearest
  // sampled pixel of the same body part, not of another part beside or in front of it (before,
  // of any part: static +0.14 dB on 02_07, +0.32 dB on 131_01 with it). (Inpainting would also
  // draw from the black outside the silhouette.)
  if (cv::countNonZero(missing) > 0 && cv::countNonZero(*valid) > 0) {
    // Inside the silhouette (where valid and missing pixels are) ext_label is the facets' part.
    const cv::Rect box = cv::boundingRect(missing | *valid);
    cv::Mat crop = out(box);
    FillFromNearestOfSameLabel((*valid)(box), missing(box), tv.ext_label(box), &crop);
    cv::bitwise_or(*valid, missing, *valid);
  }
  return out;
}

}  // namespace vbc::synthesis
