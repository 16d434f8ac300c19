#include "vbc/tracking/surface_colours.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vbc/raster/rasterizer.h"
#include "vbc/tracking/visibility.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

int SurfaceColours::NumKnown() const {
  return static_cast<int>(std::count(known.begin(), known.end(), uint8_t{1}));
}

cv::Mat ColourImage(const cv::Mat& bgr, double sigma_px) {
  VBC_CHECK(bgr.type() == CV_8UC3);
  cv::Mat image;
  bgr.convertTo(image, CV_32FC3, 1.0 / 255.0);
  if (sigma_px > 0) cv::GaussianBlur(image, image, cv::Size(), sigma_px);
  return image;
}

bool SampleColour(const cv::Mat& image, const Vec2d& pixel, Vec3d* colour,
                  Eigen::Matrix<double, 3, 2>* gradient) {
  const double x = pixel.x(), y = pixel.y();
  if (!(x >= 0 && y >= 0 && x <= image.cols - 1.001 && y <= image.rows - 1.001)) return false;
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const cv::Vec3f* row0 = image.ptr<cv::Vec3f>(y0);
  const cv::Vec3f* row1 = image.ptr<cv::Vec3f>(y0 + 1);
  for (int k = 0; k < 3; ++k) {
    const double a = row0[x0][k], b = row0[x0 + 1][k], c = row1[x0][k], d = row1[x0 + 1][k];
    (*colour)[k] = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
    if (gradient != nullptr) {
      (*gradient)(k, 0) = (1 - fy) * (b - a) + fy * (d - c);
      (*gradient)(k, 1) = (1 - fx) * (c - a) + fx * (d - b);
    }
  }
  return true;
}

SurfaceColours ObserveSurfaceColours(const FrameTracker& tracker,
                                     const FrameObservation& observation, const Pose& pose,
                                     double max_spread) {
  const Actor& actor = tracker.actor();
  const std::vector<Camera>& cameras = tracker.cameras();
  const std::vector<int>& samples = tracker.sample_vertices();
  const int num_cameras = static_cast<int>(cameras.size());
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  // Per camera, the colour of each sample vertex it sees (NaN where it does not).
  std::vector<std::vector<Vec3f>> seen(num_cameras);
  ParallelFor(num_cameras, [&](int64_t c) {
    if (observation.colour.size() <= static_cast<size_t>(c) || observation.colour[c].empty()) return;
    const MaskField& field = observation.masks[c];
    if (field.empty()) return;
    const Camera& camera = cameras[c];
    const RasterBuffers buffers = RasterizeDepth(camera, positions, actor.mesh.faces);
    seen[c].assign(samples.size(), Vec3f::Constant(std::numeric_limits<float>::quiet_NaN()));
    for (size_t i = 0; i < samples.size(); ++i) {
      Vec2d pixel;
      int x = 0, y = 0;
      if (!VisibleInBuffers(camera, buffers, positions[samples[i]], &pixel, &x, &y)) continue;
      if (field.signed_distance.at<float>(y, x) > -2) continue;
      Vec3d colour;
      if (SampleColour(observation.colour[c], pixel, &colour, nullptr)) seen[c][i] = colour.cast<float>();
    }
  });
  SurfaceColours out;
  out.colour.assign(samples.size(), Vec3f::Zero());
  out.known.assign(samples.size(), 0);
  std::vector<float> channel;
  for (size_t i = 0; i < samples.size(); ++i) {
    // Seen by two cameras at least, and alike in them: a vertex fitted to the wrong place shows
    // different things to different cameras.
    int views = 0;
    for (int c = 0; c < num_cameras; ++c) views += !seen[c].empty() && std::isfinite(seen[c][i][0]);
    if (views < 2) continue;
    bool consistent = true;
    for (int k = 0; k < 3 && consistent; ++k) {
      channel.clear();
      for (int c = 0; c < num_cameras; ++c) {
        if (!seen[c].empty() && std::isfinite(seen[c][i][k])) channel.push_back(seen[c][i][k]);
      }
      std::sort(channel.begin(), channel.end());
      out.colour[i][k] = channel[channel.size() / 2];
      // The middle half of the views (both, with two) within max_spread of each other.
      const size_t lo = channel.size() / 4, hi = channel.size() - 1 - channel.size() / 4;
      consistent = channel[hi] - channel[lo] <= max_spread;
    }
    out.known[i] = consistent;
  }
  return out;
}

double ColourMismatch(const FrameTracker& tracker, const FrameObservation& observation, const Pose& pose,
                      const SurfaceColours& reference) {
  if (reference.empty()) return -1;
  const Actor& actor = tracker.actor();
  const int num_cameras = static_cast<int>(tracker.cameras().size());
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  std::vector<double> sum(num_cameras, 0);
  std::vector<int> count(num_cameras, 0);
  ParallelFor(num_cameras, [&](int64_t c) {
    if (observation.colour.size() <= static_cast<size_t>(c) || observation.colour[c].empty()) return;
    const RasterBuffers buffers = RasterizeDepth(tracker.cameras()[c], positions, actor.mesh.faces);
    for (const ColourSample& s : tracker.VisibleColourSamples(static_cast<int>(c), positions, buffers, reference)) {
      Vec2d pixel;
      Vec3d colour;
      if (!tracker.cameras()[c].Project(positions[s.vertex].cast<double>(), &pixel) ||
          !SampleColour(observation.colour[c], pixel, &colour, nullptr))
        continue;
      sum[c] += (colour.cast<float>() - s.reference).cwiseAbs().maxCoeff();
      ++count[c];
    }
  });
  double total = 0;
  int n = 0;
  for (int c = 0; c < num_cameras; ++c) total += sum[c], n += count[c];
  return n > 0 ? total / n : -1;
}

void UpdateSurfaceColours(const SurfaceColours& observed, double rate, double max_change,
                          SurfaceColours* model) {
  VBC_CHECK(rate > 0 && rate <= 1);
  if (model->empty()) {
    *model = observed;
    return;
  }
  VBC_CHECK_EQ(model->colour.size(), observed.colour.size());
  for (size_t i = 0; i < observed.colour.size(); ++i) {
    if (!observed.known[i]) continue;
    if (!model->known[i]) {
      model->colour[i] = observed.colour[i];
      model->known[i] = 1;
      continue;
    }
    const Vec3f change = observed.colour[i] - model->colour[i];
    if (change.cwiseAbs().maxCoeff() <= max_change) model->colour[i] += static_cast<float>(rate) * change;
  }
}

}  // namespace vbc
