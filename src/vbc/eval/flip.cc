#include "vbc/eval/flip.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>

#include "vbc/eval/flip_model.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

using flip::CsfFilter;

// A 1D kernel as a float column vector for cv::sepFilter2D.
cv::Mat KernelMat(const std::vector<double>& k) {
  cv::Mat m(static_cast<int>(k.size()), 1, CV_32F);
  for (size_t i = 0; i < k.size(); ++i) m.at<float>(static_cast<int>(i)) = static_cast<float>(k[i]);
  return m;
}

cv::Mat SepFilter(const cv::Mat& plane, const cv::Mat& kernel_x, const cv::Mat& kernel_y) {
  cv::Mat out;
  cv::sepFilter2D(plane, out, CV_32F, kernel_x, kernel_y, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  return out;
}

// The separable pieces of one channel's CSF kernel: terms (normalized 1D Gaussian, weight), the
// weights being each term's share of the 2D kernel's sum, so that the weighted sum of the
// separable filters is the 2D kernel normalized to sum 1.
struct SeparableCsf {
  std::vector<std::pair<cv::Mat, double>> terms;
};

SeparableCsf MakeSeparableCsf(const FlipOptions& options, const CsfFilter& filter, int radius) {
  constexpr double kPi = 3.14159265358979323846;
  SeparableCsf csf;
  std::vector<std::pair<std::vector<double>, double>> terms;
  double total = 0;
  for (const flip::CsfTerm& term : filter) {
    if (term.a == 0) continue;
    std::vector<double> g = flip::CsfGaussian(term, options.pixels_per_degree, radius);
    double sum = 0;
    for (double v : g) sum += v;
    for (double& v : g) v /= sum;
    // The 2D term a √(π/b) g(x) g(y) sums to a √(π/b) sum².
    const double mass = term.a * std::sqrt(kPi / term.b) * sum * sum;
    terms.emplace_back(std::move(g), mass);
    total += mass;
  }
  for (auto& [g, mass] : terms) csf.terms.emplace_back(KernelMat(g), mass / total);
  return csf;
}

cv::Mat FilterCsf(const SeparableCsf& csf, const cv::Mat& plane) {
  cv::Mat out;
  for (const auto& [kernel, weight] : csf.terms) {
    const cv::Mat filtered = SepFilter(plane, kernel, kernel);
    if (out.empty()) {
      out = weight == 1 ? filtered : filtered * weight;
    } else {
      cv::scaleAdd(filtered, weight, out, out);
    }
  }
  return out;
}

// Output rows per band: the image is processed in bands of this many rows (read with the filters'
// reach above and below), so that a band's planes stay in cache and their buffers are reused.
constexpr int kBandRows = 64;

// What the per-pixel pass needs of one image (a band of it): the CSF-filtered YCxCz planes and
// the feature responses, all CV_32F.
struct FlipPlanes {
  cv::Mat ycxcz[3];
  cv::Mat edge_x, edge_y, point_x, point_y;
};

struct Filters {
  SeparableCsf csf[3];
  cv::Mat gaussian, first, second, identity;  // first and second take YCxCz's Y to Y/Yn
};

Filters MakeFilters(const FlipOptions& options) {
  Filters f;
  const int radius = flip::CsfRadius(options);
  for (int c = 0; c < 3; ++c) f.csf[c] = MakeSeparableCsf(options, flip::CsfFilters()[c], radius);
  // The features are detected on Y/Yn = (Y + 16) / 116 (flip::FeatureLuminance); the derivative
  // kernels sum to zero, so the offset drops out and the scale 1/116 goes into them.
  flip::FeatureKernels k = flip::MakeFeatureKernels(options);
  for (double& w : k.first) w /= 116;
  for (double& w : k.second) w /= 116;
  f.gaussian = KernelMat(k.gaussian);
  f.first = KernelMat(k.first);
  f.second = KernelMat(k.second);
  f.identity = KernelMat({1.0});
  return f;
}

FlipPlanes PrepareImage(const Filters& filters, const cv::Mat& bgr) {
  // sRGB bytes -> linear (a table) -> YCxCz.
  static const std::array<float, 256> kLinear = [] {
    std::array<float, 256> lut;
    for (int i = 0; i < 256; ++i) lut[i] = static_cast<float>(flip::SrgbToLinear(i / 255.0));
    return lut;
  }();
  cv::Mat planes[3];
  for (cv::Mat& p : planes) p.create(bgr.size(), CV_32F);
  for (int r = 0; r < bgr.rows; ++r) {
    const uint8_t* in = bgr.ptr<uint8_t>(r);
    float* out[3] = {planes[0].ptr<float>(r), planes[1].ptr<float>(r), planes[2].ptr<float>(r)};
    for (int c = 0; c < bgr.cols; ++c) {
      const flip::Colour<float> ycxcz = flip::LinearRgbToYcxcz(
          flip::Colour<float>{kLinear[in[3 * c + 2]], kLinear[in[3 * c + 1]], kLinear[in[3 * c]]});
      for (int k = 0; k < 3; ++k) out[k][c] = ycxcz[k];
    }
  }
  FlipPlanes p;
  for (int k = 0; k < 3; ++k) p.ycxcz[k] = FilterCsf(filters.csf[k], planes[k]);

  // Features: the Gaussian across, a derivative along (each direction shares its blur).
  const cv::Mat blur_y = SepFilter(planes[0], filters.identity, filters.gaussian);
  const cv::Mat blur_x = SepFilter(planes[0], filters.gaussian, filters.identity);
  p.edge_x = SepFilter(blur_y, filters.first, filters.identity);
  p.edge_y = SepFilter(blur_x, filters.identity, filters.first);
  p.point_x = SepFilter(blur_y, filters.second, filters.identity);
  p.point_y = SepFilter(blur_x, filters.identity, filters.second);
  return p;
}

// Row r of a plane set: pointers to its planes' rows.
struct PlaneRows {
  const float* ycxcz[3];
  const float *edge_x, *edge_y, *point_x, *point_y;
  PlaneRows(const FlipPlanes& p, int r)
      : ycxcz{p.ycxcz[0].ptr<float>(r), p.ycxcz[1].ptr<float>(r), p.ycxcz[2].ptr<float>(r)},
        edge_x(p.edge_x.ptr<float>(r)), edge_y(p.edge_y.ptr<float>(r)),
        point_x(p.point_x.ptr<float>(r)), point_y(p.point_y.ptr<float>(r)) {}
  flip::Colour<float> HuntLab(int c) const {
    return flip::LinearRgbToHuntLab(
        flip::YcxczToLinearRgb(flip::Colour<float>{ycxcz[0][c], ycxcz[1][c], ycxcz[2][c]}));
  }
  float Edge(int c) const { return std::sqrt(edge_x[c] * edge_x[c] + edge_y[c] * edge_y[c]); }
  float Point(int c) const { return std::sqrt(point_x[c] * point_x[c] + point_y[c] * point_y[c]); }
};

void CheckImages(const cv::Mat& test, const cv::Mat& reference) {
  VBC_CHECK_EQ(test.type(), CV_8UC3);
  VBC_CHECK_EQ(reference.type(), CV_8UC3);
  VBC_CHECK(test.size() == reference.size());
}

}  // namespace

cv::Mat ComputeFlipMap(const FlipOptions& options, const cv::Mat& test, const cv::Mat& reference) {
  CheckImages(test, reference);
  const Filters filters = MakeFilters(options);
  const flip::ColourDifference colour_difference(options);
  const int reach = std::max(flip::CsfRadius(options), flip::FeatureRadius(options));
  cv::Mat error(test.size(), CV_32F);
  for (int band = 0; band < test.rows; band += kBandRows) {
    // The band's rows and the rows its filters read (its own planes are exact on its rows).
    const int end = std::min(test.rows, band + kBandRows);
    const int read_begin = std::max(0, band - reach), read_end = std::min(test.rows, end + reach);
    const FlipPlanes t = PrepareImage(filters, test.rowRange(read_begin, read_end));
    const FlipPlanes g = PrepareImage(filters, reference.rowRange(read_begin, read_end));
    for (int r = band; r < end; ++r) {
      const PlaneRows tr(t, r - read_begin), gr(g, r - read_begin);
      float* out = error.ptr<float>(r);
      for (int c = 0; c < test.cols; ++c) {
        const float colour = colour_difference(tr.HuntLab(c), gr.HuntLab(c));
        out[c] = flip::FlipError(options, colour, tr.Edge(c), gr.Edge(c), tr.Point(c), gr.Point(c));
      }
    }
  }
  return error;
}

double ComputeFlip(const FlipOptions& options, const cv::Mat& test, const cv::Mat& reference,
                   const cv::Mat& region) {
  CheckImages(test, reference);
  VBC_CHECK_EQ(region.type(), CV_8UC1);
  VBC_CHECK(region.size() == test.size());
  // The region's box grown by the filters' reach: its pixels see what they see in the whole image.
  const cv::Rect box = cv::boundingRect(region);
  VBC_CHECK(!box.empty());
  const int reach = std::max(flip::CsfRadius(options), flip::FeatureRadius(options));
  const cv::Rect grown = cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach,
                                  box.height + 2 * reach) &
                         cv::Rect(0, 0, test.cols, test.rows);
  const cv::Mat error = ComputeFlipMap(options, test(grown), reference(grown));
  return cv::mean(error, region(grown))[0];
}

}  // namespace vbc
