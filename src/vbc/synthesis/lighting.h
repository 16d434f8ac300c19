// The studio's lighting, estimated from the database (an addition to Xu et al. 2011).
//
// A studio's lights are fixed in the world, so the shading of a surface point depends on where its
// normal points: a database image of the actor turned another way, or in another pose, shows each
// point lit as it was then, not as the target frame's pose lights it. The copied pixels carry that
// shading into the result (a shirt's side that faced the key light in the source stays bright when
// the target turns it away), and the temporal filter averages colours whose shading changes as the
// actor turns.
//
// The model: colour = camera gain x albedo x irradiance(n, v), per linear RGB channel, where the
// irradiance is a quadratic polynomial of the unit world normal n (the span of spherical harmonics
// up to order 2, which holds 99% of a Lambertian surface's response to distant light), less the
// main light's share where the actor shadows itself: s (1 - v) max(0, n . l), with l the main
// light's direction and v the point's visibility from it (a shadow map of the posed mesh). It is
// fitted on samples of the tracked database meshes' vertices, seen in several cameras and frames,
// by alternating least squares with Huber weights (self-shadows, specular highlights and tracking
// error are outliers). Synthesis multiplies a copied colour by irradiance(n_target) /
// irradiance(n_source), the ratio of the same surface point's irradiance in the two poses (and
// divides out the source camera's fitted colour response).
//
// Per body part (optional, the default in synthesis), the quadratic and the self-shadow term are
// fitted for each part's vertices, drawn toward the whole body's by a ridge (albedos and camera
// gains stay shared): parts differ in how the model misses them (skin and cloth, folds, the
// floor's bounce on the legs), and one lighting for the whole body passes those misses to the
// camera gains.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/geometry/types.h"
#include "vbc/util/json_io.h"

namespace vbc {

class LightingModel {
 public:
  static constexpr int kNumBasis = 9;
  // The basis at unit normal n: 1, x, y, z, xy, yz, xz, x^2 - y^2, 3 z^2 - 1.
  static std::array<float, kNumBasis> Basis(const Vec3f& n);

  LightingModel() = default;
  // `shadow`: the main light's coefficient s (per channel; 0 = no self-shadow term) along
  // `to_light` (world, toward the light).
  explicit LightingModel(const std::array<Vec3f, kNumBasis>& coefficients, const Vec3f& shadow = Vec3f::Zero(),
                         const Vec3f& to_light = Vec3f::UnitY());

  // Whether a model is set (a default-constructed one is not: its gains are 1).
  bool valid() const { return valid_; }
  const std::array<Vec3f, kNumBasis>& coefficients() const { return coefficients_; }

  const Vec3f& shadow_coefficient() const { return shadow_; }
  const Vec3f& to_light() const { return to_light_; }
  bool has_shadow_term() const { return valid_ && shadow_ != Vec3f::Zero(); }

  // Irradiance per linear RGB channel at world normal `normal` (normalized here) and visibility
  // from the main light `visibility` in [0, 1] (up to the model's common scale, which ratios
  // cancel), with the lighting of body part `part` (-1, or a part the model has none for: the
  // whole body's).
  Vec3f Irradiance(const Vec3f& normal, float visibility = 1, int part = -1) const;

  // Per-part lighting: the quadratic's coefficients and the self-shadow coefficient of each part
  // (index = part), each with a positive mean irradiance; empty = the whole body's for every part.
  int num_parts() const { return static_cast<int>(part_coefficients_.size()); }
  const std::vector<std::array<Vec3f, kNumBasis>>& part_coefficients() const { return part_coefficients_; }
  // InputError when the sizes differ or a part's mean irradiance is not positive and finite.
  void set_part_lighting(std::vector<std::array<Vec3f, kNumBasis>> coefficients, std::vector<Vec3f> shadow);
  // Irradiance(to) / Irradiance(from) per channel, also divided by database camera `camera`'s
  // fitted colour response (gains average 1 over the cameras: a colour as a mean camera would see
  // it; camera -1 = none), each clamped to [1 / max_gain, max_gain] (irradiances are floored at a
  // twentieth of the model's mean, so a normal the fit never saw cannot blow a ratio up).
  // (1, 1, 1) for an invalid model.
  Vec3f Gain(const Vec3f& to, float to_visibility, const Vec3f& from, float from_visibility, int camera = -1,
             float max_gain = 2.0f) const;
  // The same from two irradiances (Irradiance's values, or interpolations of them).
  Vec3f GainOf(const Vec3f& to_irradiance, const Vec3f& from_irradiance, int camera = -1, float max_gain = 2.0f) const;

  // Per database camera, the colour response (linear RGB gain) fitted with the lighting; empty =
  // every camera 1.
  const std::vector<Vec3f>& camera_gains() const { return camera_gains_; }
  void set_camera_gains(std::vector<Vec3f> gains) { camera_gains_ = std::move(gains); }

  Json ToJson() const;
  // InputError naming `source` on a malformed object.
  static LightingModel FromJson(const Json& json, const std::string& source);

 private:
  std::array<Vec3f, kNumBasis> coefficients_{};
  std::vector<std::array<Vec3f, kNumBasis>> part_coefficients_;
  std::vector<Vec3f> part_shadow_;
  std::vector<Vec3f> camera_gains_;
  Vec3f shadow_ = Vec3f::Zero(), to_light_ = Vec3f::UnitY();
  float floor_ = 0;  // per-channel floor of the irradiance, a twentieth of its mean over the sphere
  bool valid_ = false;
};

// One vertex seen in one image: its colour (linear RGB) and posed world normal (unit).
struct LightingSample {
  int vertex = 0;  // identifies the surface point across images (albedo)
  int camera = 0;  // identifies the camera (gain)
  Vec3f rgb = Vec3f::Zero();
  Vec3f normal = Vec3f::UnitZ();
  float visibility = 1;  // from the main light, [0, 1]
  int part = -1;         // the vertex's body part (per-part lighting); -1 = none
};

struct LightingFitOptions {
  int iterations = 15;
  // Huber threshold on the relative residual |colour - model| / model.
  double huber = 0.08;
  // Vertices seen in fewer samples carry no information on the lighting and are left out.
  int min_samples_per_vertex = 3;
  // Too few vertices left: no model (LightingFit::model invalid).
  int min_vertices = 50;
  // Per-part lighting (the samples' `part`): each part's coefficients drawn toward the whole
  // body's by a ridge of `part_ridge` times the mean diagonal of the part's normal equations (0 =
  // each part on its own; 05_02, full mode: 0 26.23 dB / SSIM 0.8204, 0.03 26.15 / 0.8210, 0.3
  // 26.03, the whole body's alone 26.01 / 0.8213); parts with fewer than `min_part_samples`
  // samples take the whole body's.
  bool per_part = false;
  double part_ridge = 0.03;
  int min_part_samples = 200;
  void Check() const;
};

struct LightingFit {
  LightingModel model;  // invalid when there was too little to fit
  int samples = 0;      // used
  int vertices = 0;     // used
  // Median relative residual |colour - model| / model with albedo and gain alone (flat lighting)
  // and with the fitted irradiance: how much of the colours' variation the lighting explains.
  double median_flat = 0, median_fitted = 0;
  Json ToJson() const;
};

// Fits the model on `samples` (see above). `num_vertices` and `num_cameras` bound their ids.
// `to_light` (world, toward the main light; zero = no self-shadow term) is the direction the
// samples' visibilities were computed for.
LightingFit FitLighting(const std::vector<LightingSample>& samples, int num_vertices, int num_cameras,
                        const LightingFitOptions& options = {}, const Vec3f& to_light = Vec3f::Zero());

// Display (sRGB) byte <-> linear [0, 1].
float SrgbByteToLinear(uint8_t value);
uint8_t LinearToSrgbByte(float linear);
// A BGR display colour multiplied by `gain_rgb` (RGB order) in linear light.
cv::Vec3b ApplyGain(const cv::Vec3b& bgr, const Vec3f& gain_rgb);
cv::Vec3f ApplyGain(const cv::Vec3f& bgr, const Vec3f& gain_rgb);

}  // namespace vbc
