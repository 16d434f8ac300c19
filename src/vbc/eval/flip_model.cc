#include "vbc/eval/flip_model.h"

#include <algorithm>
#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

void FlipOptions::Check() const {
  if (!(pixels_per_degree > 0) || !std::isfinite(pixels_per_degree))
    VBC_THROW_INPUT("flip.pixels_per_degree = {}: must be finite and > 0", pixels_per_degree);
  if (!(qc > 0 && qc <= 1)) VBC_THROW_INPUT("flip.qc = {}: must be in (0, 1]", qc);
  if (!(pc > 0 && pc < 1)) VBC_THROW_INPUT("flip.pc = {}: must be in (0, 1)", pc);
  if (!(pt > 0 && pt < 1)) VBC_THROW_INPUT("flip.pt = {}: must be in (0, 1)", pt);
  if (!(qf > 0 && qf <= 1)) VBC_THROW_INPUT("flip.qf = {}: must be in (0, 1]", qf);
  if (!(feature_width_deg > 0) || !std::isfinite(feature_width_deg))
    VBC_THROW_INPUT("flip.feature_width_deg = {}: must be finite and > 0", feature_width_deg);
  // Kernels wider than any image are a unit mistake (ppd in pixels per radian, say).
  if (flip::CsfRadius(*this) > 512 || flip::FeatureRadius(*this) > 512)
    VBC_THROW_INPUT("flip.pixels_per_degree = {}: the filters would reach over 512 pixels",
                    pixels_per_degree);
}

namespace flip {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Rescales the positive entries to sum 1 and the negative ones to sum -1.
void NormalizeSigned(std::vector<double>* k) {
  double positive = 0, negative = 0;
  for (double v : *k) (v > 0 ? positive : negative) += v;
  for (double& v : *k) v /= v > 0 ? positive : -negative;
}

}  // namespace

const std::array<CsfFilter, 3>& CsfFilters() {
  // The paper's CSF parameters (a1, b1), (a2, b2) per channel.
  static const std::array<CsfFilter, 3> filters = {{
      {{{1.0, 0.0047}, {0.0, 1e-5}}},    // achromatic (Y)
      {{{1.0, 0.0053}, {0.0, 1e-5}}},    // red-green (Cx)
      {{{34.1, 0.04}, {13.5, 0.025}}},   // blue-yellow (Cz)
  }};
  return filters;
}

int CsfRadius(const FlipOptions& options) {
  double b_max = 0;
  for (const CsfFilter& filter : CsfFilters())
    for (const CsfTerm& term : filter) b_max = std::max(b_max, term.b);
  return static_cast<int>(std::ceil(3 * std::sqrt(b_max / (2 * kPi * kPi)) * options.pixels_per_degree));
}

std::vector<double> CsfGaussian(const CsfTerm& term, double pixels_per_degree, int radius) {
  std::vector<double> g(2 * radius + 1);
  for (int i = -radius; i <= radius; ++i) {
    const double x = i / pixels_per_degree;
    g[i + radius] = std::exp(-kPi * kPi * x * x / term.b);
  }
  return g;
}

double FeatureSigma(const FlipOptions& options) {
  return 0.5 * options.feature_width_deg * options.pixels_per_degree;
}

int FeatureRadius(const FlipOptions& options) {
  return static_cast<int>(std::ceil(3 * FeatureSigma(options)));
}

FeatureKernels MakeFeatureKernels(const FlipOptions& options) {
  const double sigma = FeatureSigma(options);
  const int r = FeatureRadius(options);
  FeatureKernels k;
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    const double x = i, g = std::exp(-x * x / (2 * sigma * sigma));
    k.gaussian.push_back(g);
    k.first.push_back(-x / (sigma * sigma) * g);
    k.second.push_back((x * x / (sigma * sigma) - 1) / (sigma * sigma) * g);
    sum += g;
  }
  for (double& g : k.gaussian) g /= sum;
  NormalizeSigned(&k.first);
  NormalizeSigned(&k.second);
  return k;
}

double SrgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

const ColourMatrices& GetColourMatrices() {
  static const ColourMatrices matrices = [] {
    // sRGB primaries, D65 (IEC 61966-2-1).
    ColourMatrices t = {{{0.4124564, 0.3575761, 0.1804375},
                         {0.2126729, 0.7151522, 0.0721750},
                         {0.0193339, 0.1191920, 0.9503041}},
                        {},
                        {}};
    const auto& m = t.xyz_from_rgb;
    for (int i = 0; i < 3; ++i) t.white[i] = m[i][0] + m[i][1] + m[i][2];
    // The inverse by cofactors (cyclic indices carry the signs).
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const int r0 = (j + 1) % 3, r1 = (j + 2) % 3, c0 = (i + 1) % 3, c1 = (i + 2) % 3;
        t.rgb_from_xyz[i][j] = (m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]) / det;
      }
    }
    return t;
  }();
  return matrices;
}

ColourDifference::ColourDifference(const FlipOptions& options)
    : qc_(options.qc), pt_(options.pt) {
  // The largest difference: pure green against pure blue.
  cmax_ = std::pow(HyAb(LinearRgbToHuntLab(Colour<double>{0, 1, 0}), LinearRgbToHuntLab(Colour<double>{0, 0, 1})), qc_);
  pc_cmax_ = options.pc * cmax_;
  low_slope_ = pt_ / pc_cmax_;
  high_slope_ = (1 - pt_) / (cmax_ - pc_cmax_);
}

}  // namespace flip
}  // namespace vbc
