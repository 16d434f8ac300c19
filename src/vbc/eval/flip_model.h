// The pieces of ꟻLIP (flip.h) both its implementations share: colour spaces, the contrast
// sensitivity and feature kernels' parameters and 1D factors, and the per-pixel error formulas.
// Internal to the eval library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "vbc/eval/flip.h"

namespace vbc::flip {

// One Gaussian term a √(π/b) exp(-π² x² / b) of a spatial CSF filter, x in degrees.
struct CsfTerm {
  double a = 0, b = 0;
};
// A channel's filter: one or two terms (a term with a = 0 is absent).
using CsfFilter = std::array<CsfTerm, 2>;
// The paper's CSFs of Y (achromatic), Cx (red-green) and Cz (blue-yellow), in this order.
const std::array<CsfFilter, 3>& CsfFilters();
// Radius in pixels of every CSF kernel: ceil(3 √(b_max / (2π²)) ppd).
int CsfRadius(const FlipOptions& options);
// exp(-π² x² / b) at x = -r..r pixels (2r + 1 values), not normalized.
std::vector<double> CsfGaussian(const CsfTerm& term, double pixels_per_degree, int radius);

// The feature detectors' σ in pixels (w/2 · ppd) and radius ceil(3σ).
double FeatureSigma(const FlipOptions& options);
int FeatureRadius(const FlipOptions& options);
// 1D factors of the separable feature kernels at -r..r: the Gaussian (sums to 1), its first
// derivative and its second derivative (each: positive weights sum to 1, negative ones to -1).
// The 2D kernels are first(x) gaussian(y) and second(x) gaussian(y) (and transposed); the
// normalization of the factors is the 2D kernels' own.
struct FeatureKernels {
  std::vector<double> gaussian, first, second;
};
FeatureKernels MakeFeatureKernels(const FlipOptions& options);

// sRGB (in [0, 1]) to linear.
double SrgbToLinear(double c);

// Colour matrices: XYZ from linear RGB (sRGB primaries, D65), its inverse, the white (the XYZ of
// linear RGB (1, 1, 1)).
struct ColourMatrices {
  double xyz_from_rgb[3][3];
  double rgb_from_xyz[3][3];
  double white[3];
};
const ColourMatrices& GetColourMatrices();

// The per-pixel formulas, in double (the reference) or float (ComputeFlipMap).
template <typename T>
using Colour = std::array<T, 3>;

// Linear RGB <-> YCxCz.
template <typename T>
Colour<T> LinearRgbToYcxcz(const Colour<T>& rgb) {
  const ColourMatrices& m = GetColourMatrices();
  T xyz[3];
  for (int i = 0; i < 3; ++i) {
    xyz[i] = static_cast<T>((m.xyz_from_rgb[i][0] * rgb[0] + m.xyz_from_rgb[i][1] * rgb[1] +
                             m.xyz_from_rgb[i][2] * rgb[2]) / m.white[i]);
  }
  return {T(116) * xyz[1] - T(16), T(500) * (xyz[0] - xyz[1]), T(200) * (xyz[1] - xyz[2])};
}

template <typename T>
Colour<T> YcxczToLinearRgb(const Colour<T>& ycxcz) {
  const ColourMatrices& m = GetColourMatrices();
  const T y = (ycxcz[0] + T(16)) / T(116);
  const T xyz[3] = {static_cast<T>(m.white[0]) * (y + ycxcz[1] / T(500)),
                    static_cast<T>(m.white[1]) * y,
                    static_cast<T>(m.white[2]) * (y - ycxcz[2] / T(200))};
  Colour<T> rgb;
  for (int i = 0; i < 3; ++i) {
    rgb[i] = static_cast<T>(m.rgb_from_xyz[i][0]) * xyz[0] + static_cast<T>(m.rgb_from_xyz[i][1]) * xyz[1] +
             static_cast<T>(m.rgb_from_xyz[i][2]) * xyz[2];
  }
  return rgb;
}

// The cube root of t > 0: std::cbrt in double (the reference); in float an exponent-third first
// guess refined by two Halley steps (cubic convergence: relative error below 1e-7, float's own).
inline double CubeRoot(double t) { return std::cbrt(t); }
inline float CubeRoot(float t) {
  uint32_t bits;
  std::memcpy(&bits, &t, sizeof bits);
  bits = bits / 3 + 709921077u;  // a third of the exponent (and the mantissa's top), biased
  float y;
  std::memcpy(&y, &bits, sizeof y);
  for (int i = 0; i < 2; ++i) {
    const float y3 = y * y * y;
    y *= (y3 + 2 * t) / (2 * y3 + t);
  }
  return y;
}

// Linear RGB (clamped to [0, 1] first) to Hunt-adjusted CIELAB (L*, L* a*/100, L* b*/100).
template <typename T>
Colour<T> LinearRgbToHuntLab(const Colour<T>& rgb) {
  const ColourMatrices& m = GetColourMatrices();
  constexpr T kDelta = T(6) / T(29);
  T f[3];
  for (int i = 0; i < 3; ++i) {
    T v = 0;
    for (int j = 0; j < 3; ++j) v += static_cast<T>(m.xyz_from_rgb[i][j]) * std::clamp(rgb[j], T(0), T(1));
    v /= static_cast<T>(m.white[i]);
    // CIELAB's f(t).
    f[i] = v > kDelta * kDelta * kDelta ? CubeRoot(v) : v / (3 * kDelta * kDelta) + T(4) / T(29);
  }
  const T l = T(116) * f[1] - T(16);
  return {l, T(0.01) * l * T(500) * (f[0] - f[1]), T(0.01) * l * T(200) * (f[1] - f[2])};
}

// The achromatic channel the features are detected on: Y/Yn = (Y + 16) / 116, from YCxCz's Y.
template <typename T>
T FeatureLuminance(T y) {
  return (y + T(16)) / T(116);
}

// HyAB distance |ΔL| + ‖(Δa, Δb)‖.
template <typename T>
T HyAb(const Colour<T>& a, const Colour<T>& b) {
  const T da = a[1] - b[1], db = a[2] - b[2];
  return std::abs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

// Maps Hunt-adjusted Lab pairs to the colour difference in [0, 1] (HyAB, ^qc, the piecewise
// linear map with cmax); cmax is computed once.
class ColourDifference {
 public:
  explicit ColourDifference(const FlipOptions& options);
  template <typename T>
  T operator()(const Colour<T>& lab_test, const Colour<T>& lab_reference) const {
    const T e = std::pow(HyAb(lab_test, lab_reference), static_cast<T>(qc_));
    const T mapped = e < static_cast<T>(pc_cmax_)
                         ? static_cast<T>(low_slope_) * e
                         : static_cast<T>(pt_) + static_cast<T>(high_slope_) * (e - static_cast<T>(pc_cmax_));
    return std::min(mapped, T(1));
  }

 private:
  double qc_, pc_cmax_, cmax_, low_slope_, high_slope_, pt_;
};

// The final error from the colour difference and the two images' edge and point magnitudes.
template <typename T>
T FlipError(const FlipOptions& options, T colour_difference, T edge_test, T edge_reference,
            T point_test, T point_reference) {
  const T feature_difference =
      std::max(std::abs(edge_test - edge_reference), std::abs(point_test - point_reference)) *
      static_cast<T>(1 / std::sqrt(2.0));
  const T feature = std::pow(feature_difference, static_cast<T>(options.qf));
  return std::pow(colour_difference, T(1) - feature);
}

}  // namespace vbc::flip
