// ComputeFlipMapReference: ꟻLIP with each 2D kernel built from its formula and applied by a
// direct double-precision sum per pixel (no separation, no float), for the tests.
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "vbc/eval/flip.h"
#include "vbc/eval/flip_model.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A (2r + 1)² kernel, row-major, index (dy + r) (2r + 1) + dx + r.
struct Kernel2D {
  int radius = 0;
  std::vector<double> w;
  double at(int dx, int dy) const { return w[(dy + radius) * (2 * radius + 1) + dx + radius]; }
};

Kernel2D CsfKernel(const FlipOptions& options, const flip::CsfFilter& filter) {
  Kernel2D k;
  k.radius = flip::CsfRadius(options);
  double sum = 0;
  for (int dy = -k.radius; dy <= k.radius; ++dy) {
    for (int dx = -k.radius; dx <= k.radius; ++dx) {
      const double x2 = (dx * dx + dy * dy) / (options.pixels_per_degree * options.pixels_per_degree);
      double v = 0;
      for (const flip::CsfTerm& t : filter)
        if (t.a != 0) v += t.a * std::sqrt(kPi / t.b) * std::exp(-kPi * kPi * x2 / t.b);
      k.w.push_back(v);
      sum += v;
    }
  }
  for (double& v : k.w) v /= sum;
  return k;
}

// d/dx (order 1) or d²/dx² (order 2) of the Gaussian of the feature detectors, along x or y;
// positive weights scaled to sum 1, negative ones to -1.
Kernel2D FeatureKernel(const FlipOptions& options, int order, bool along_y) {
  const double s = flip::FeatureSigma(options);
  Kernel2D k;
  k.radius = flip::FeatureRadius(options);
  for (int dy = -k.radius; dy <= k.radius; ++dy) {
    for (int dx = -k.radius; dx <= k.radius; ++dx) {
      const double u = along_y ? dy : dx;
      const double g = std::exp(-(dx * dx + dy * dy) / (2 * s * s));
      k.w.push_back(order == 1 ? -u / (s * s) * g : (u * u / (s * s) - 1) / (s * s) * g);
    }
  }
  double positive = 0, negative = 0;
  for (double v : k.w) (v > 0 ? positive : negative) += v;
  for (double& v : k.w) v /= v > 0 ? positive : -negative;
  return k;
}

// Correlation at (r, c) with replicated borders.
double Apply(const Kernel2D& k, const std::vector<double>& plane, int rows, int cols, int r, int c) {
  double sum = 0;
  for (int dy = -k.radius; dy <= k.radius; ++dy) {
    const int rr = std::clamp(r + dy, 0, rows - 1);
    for (int dx = -k.radius; dx <= k.radius; ++dx) {
      const int cc = std::clamp(c + dx, 0, cols - 1);
      sum += k.at(dx, dy) * plane[rr * cols + cc];
    }
  }
  return sum;
}

struct ReferencePlanes {
  std::vector<double> ycxcz[3];
  std::vector<double> edge, point;
};

ReferencePlanes Prepare(const FlipOptions& options, const cv::Mat& bgr) {
  const int rows = bgr.rows, cols = bgr.cols, n = rows * cols;
  std::vector<double> raw[3], luminance(n);
  for (auto& p : raw) p.resize(n);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(r, c);
      const flip::Colour<double> ycxcz = flip::LinearRgbToYcxcz(flip::Colour<double>{
          flip::SrgbToLinear(p[2] / 255.0), flip::SrgbToLinear(p[1] / 255.0),
          flip::SrgbToLinear(p[0] / 255.0)});
      for (int k = 0; k < 3; ++k) raw[k][r * cols + c] = ycxcz[k];
      luminance[r * cols + c] = flip::FeatureLuminance(ycxcz[0]);
    }
  }
  Kernel2D csf[3];
  for (int k = 0; k < 3; ++k) csf[k] = CsfKernel(options, flip::CsfFilters()[k]);
  const Kernel2D gx = FeatureKernel(options, 1, false), gy = FeatureKernel(options, 1, true);
  const Kernel2D pxx = FeatureKernel(options, 2, false), pyy = FeatureKernel(options, 2, true);
  ReferencePlanes out;
  for (auto& p : out.ycxcz) p.resize(n);
  out.edge.resize(n);
  out.point.resize(n);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const int i = r * cols + c;
      for (int k = 0; k < 3; ++k) out.ycxcz[k][i] = Apply(csf[k], raw[k], rows, cols, r, c);
      out.edge[i] = std::hypot(Apply(gx, luminance, rows, cols, r, c), Apply(gy, luminance, rows, cols, r, c));
      out.point[i] = std::hypot(Apply(pxx, luminance, rows, cols, r, c), Apply(pyy, luminance, rows, cols, r, c));
    }
  }
  return out;
}

}  // namespace

cv::Mat ComputeFlipMapReference(const FlipOptions& options, const cv::Mat& test,
                                const cv::Mat& reference) {
  VBC_CHECK_EQ(test.type(), CV_8UC3);
  VBC_CHECK_EQ(reference.type(), CV_8UC3);
  VBC_CHECK(test.size() == reference.size());
  const ReferencePlanes t = Prepare(options, test), g = Prepare(options, reference);
  const flip::ColourDifference colour_difference(options);
  cv::Mat error(test.size(), CV_32F);
  for (int i = 0; i < test.rows * test.cols; ++i) {
    const flip::Colour<double> lab_t = flip::LinearRgbToHuntLab(
        flip::YcxczToLinearRgb(flip::Colour<double>{t.ycxcz[0][i], t.ycxcz[1][i], t.ycxcz[2][i]}));
    const flip::Colour<double> lab_g = flip::LinearRgbToHuntLab(
        flip::YcxczToLinearRgb(flip::Colour<double>{g.ycxcz[0][i], g.ycxcz[1][i], g.ycxcz[2][i]}));
    error.at<float>(i / test.cols, i % test.cols) = static_cast<float>(flip::FlipError(
        options, colour_difference(lab_t, lab_g), t.edge[i], g.edge[i], t.point[i], g.point[i]));
  }
  return error;
}

}  // namespace vbc
