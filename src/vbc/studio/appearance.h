// The virtual studio's renderer (DESIGN.md §6): what a studio camera sees of the actor in a known
// pose. The appearance changes with pose in ways a static texture cannot reproduce, as in the
// paper's real studio (Xu et al. 2011, §3 and §7), so that the method's parts matter:
//  - textured albedo (per material, trilinear mipmapping: the level from the face's texel density,
//    the pixel's depth and the viewing angle, so fine detail such as denim does not alias), lit by fixed studio lights (key, fill, rim: Lambert
//    diffuse + Blinn-Phong specular; they stay in the world, they do not follow the camera) and an
//    ambient term;
//  - self-shadows from a shadow map per shadowing light (the actor rasterized from a distant
//    perspective camera along the light, percentage-closer filtering, depth + normal-offset bias);
//    the key light's shadow also falls on the floor;
//  - pose-dependent cloth folds near elbows, knees, hips, shoulders and the waist: stripes across
//    the limb (perpendicular to the bone axis, periodic along it) that tilt the normal and darken
//    the troughs, with an amplitude that follows the joint's bend (0 when straight), strongest on
//    the inside of the bend, limited to a window around the joint. The stripe phase is a function
//    of each vertex's REST position (its coordinate along the rest bone axis plus a wobble around
//    the limb), so folds stick to the cloth and are stable over time;
//  - crease darkening (an ambient-occlusion-like factor) inside strongly bent joints;
//  - a studio backdrop: a floor disc fading into a cyclorama wall with a vertical gradient;
//  - per-camera colour response (gain and offset per channel, applied after shading) and sensor
//    noise seeded from a key and the pixel index (deterministic, independent of threading);
//  - supersampling: RasterOptions::supersample s x s samples per pixel (default 2 x 2) give the
//    coverage; shading is evaluated once per pixel at the front-most covered sample (as MSAA
//    does) and blended with the backdrop by coverage. The foreground mask is exact: coverage of at
//    least half the samples.
//
// Colours: options are linear RGB in [0, 1] (lights, ambient) or display RGB in [0, 1] (backdrop,
// floor); textures are display (sRGB) BGR bytes, converted to linear for lighting and back. Output
// images are BGR bytes (OpenCV). Lens distortion of the camera is ignored (undistorted images).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "vbc/body/actor.h"
#include "vbc/camera/camera.h"
#include "vbc/geometry/types.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/studio/cloth_folds.h"

namespace vbc {

// A directional studio light, fixed in the world.
struct StudioLight {
  // Direction from the actor toward the light, world coordinates (normalized on use); nonzero.
  Vec3f direction_to_light = Vec3f(0, 1, 0);
  // Linear RGB colour, each in [0, 1].
  Vec3f color = Vec3f(1, 1, 1);
  // Radiance multiplier, >= 0 (0 switches the light off).
  float intensity = 1.0f;
  // Whether the light has a shadow map (self-shadows; the key light's also falls on the floor).
  bool casts_shadow = false;
};

struct StudioOptions {
  // Seed of everything random in the studio (camera responses, noise); any value.
  uint64_t seed = 1;
  // Samples per pixel along each axis for coverage and the mask (s x s per pixel), 1..4.
  int supersample = 2;

  // ---- lights (world directions toward the light; the actor at rest faces +Z, its left is +X)
  // Key: high, front-left of the actor's rest facing; warm; casts shadows.
  StudioLight key{Vec3f(0.55f, 0.75f, 0.60f), Vec3f(1.0f, 0.95f, 0.88f), 1.05f, true};
  // Fill: lower, front-right; cool and weaker; no shadow.
  StudioLight fill{Vec3f(-0.70f, 0.25f, 0.55f), Vec3f(0.85f, 0.92f, 1.0f), 0.35f, false};
  // Rim: high behind; outlines the silhouette; no shadow.
  StudioLight rim{Vec3f(-0.30f, 0.65f, -0.85f), Vec3f(1.0f, 1.0f, 1.0f), 0.50f, false};
  // Ambient (sky) light, linear RGB each in [0, 1], and its intensity, >= 0.
  Vec3f ambient_color = Vec3f(0.95f, 0.97f, 1.0f);
  float ambient_intensity = 0.28f;
  // Overall exposure multiplier of the lit actor, > 0.
  float exposure = 1.0f;

  // ---- specular (Blinn-Phong, the same for all materials)
  // Specular strength relative to the light, [0, 1].
  float specular_strength = 0.10f;
  // Blinn-Phong exponent, [1, 512].
  float specular_exponent = 24.0f;

  // ---- shadows
  // Shadow map resolution, pixels per side, [64, 4096].
  int shadow_map_size = 512;
  // Depth bias, metres along the light, >= 0.
  float shadow_bias_m = 0.012f;
  // Offset of the lookup point along the surface normal, in shadow-map texels, >= 0.
  float shadow_normal_offset_texels = 1.5f;
  // Percentage-closer filter radius in texels: (2r + 1)^2 taps, 0..3.
  int shadow_pcf_radius = 1;
  // Fraction of a shadowing light's direct light blocked in full shadow, [0, 1].
  float shadow_strength = 1.0f;
  // Darkening of the floor in the key light's full shadow, [0, 1].
  float floor_shadow = 0.35f;
  // Render the empty set: backdrop and floor without the actor or its shadow (a background plate).
  bool hide_actor = false;

  // ---- pose-dependent cloth folds and creases
  // Fold amplitude multiplier, [0, 4]; 0 switches folds off.
  float fold_strength = 1.0f;
  // Fold period along the bone axis, metres, (0.005, 0.5).
  float fold_period_m = 0.032f;
  // Half-width of the fold window around a joint, as a fraction of the bone length, (0, 1].
  float fold_window = 0.45f;
  // Bend (degrees) below which there are no folds, and at which they reach full amplitude;
  // 0 <= min < full <= 180.
  float fold_min_bend_deg = 8.0f;
  float fold_full_bend_deg = 90.0f;
  // Amplitude on the outside of the bend relative to the inside, [0, 1].
  float fold_outside = 0.50f;
  // Normal tilt along the bone axis at full amplitude, radians-like (tangent of the tilt), [0, 2].
  float fold_normal_tilt = 0.8f;
  // Darkening of the fold troughs at full amplitude, [0, 1].
  float fold_darkening = 0.35f;
  // Darkening inside a fully bent joint (ambient-occlusion-like), [0, 1]; 0 switches it off.
  float crease_darkening = 0.45f;
  // Bend (degrees) at which the crease starts and at which it is fully dark; 0 <= min < full <= 180.
  float crease_min_bend_deg = 30.0f;
  float crease_full_bend_deg = 130.0f;

  // ---- sensor
  // Standard deviation of the additive sensor noise, 8-bit levels, [0, 32].
  float noise_sigma = 1.6f;
  // Per-camera colour response spread: gain in 1 +- gain spread, offset in +- offset spread
  // (display units, [0, 1] scale), uniform per channel; each in [0, 0.5].
  float response_gain_spread = 0.06f;
  float response_offset_spread = 4.0f / 255.0f;

  // ---- backdrop (display RGB, each in [0, 1])
  // Cyclorama wall colour at the floor and at the top, a vertical gradient.
  Vec3f backdrop_bottom = Vec3f(0.66f, 0.67f, 0.70f);
  Vec3f backdrop_top = Vec3f(0.40f, 0.42f, 0.46f);
  // Floor colour at the centre of the studio; it fades into backdrop_bottom toward the wall.
  Vec3f floor_color = Vec3f(0.52f, 0.50f, 0.48f);
  // Cyclorama: radius of the floor disc / wall around the origin and the wall height, metres, > 0.
  float cyclorama_radius_m = 8.0f;
  float cyclorama_height_m = 5.0f;

  // Throws InputError naming the field, the value and the broken rule.
  void Check() const;
};

// Colour response of one camera: display = gain * display + offset, per channel (RGB).
struct CameraResponse {
  Vec3f gain = Vec3f(1, 1, 1);
  Vec3f offset = Vec3f(0, 0, 0);
};

// The response of camera `camera_index` (>= 0) of a rig, seeded by options.seed: gain 1 +- spread,
// offset +- spread, uniform per channel. Deterministic.
CameraResponse MakeCameraResponse(const StudioOptions& options, int camera_index);

// One rendered studio view, camera.width x camera.height.
struct StudioView {
  cv::Mat image;     // CV_8UC3, BGR
  cv::Mat mask;      // CV_8UC1, 255 = actor (coverage of at least half the samples), else 0
  cv::Mat coverage;  // CV_8UC1, covered sample fraction x 255 (the actor's alpha)
  cv::Mat head_mask;  // CV_8UC1, 255 where `mask` is and the front-most sample's face is one of
                      // the actor's head facets (Actor::head_faces), else 0
};

// Renders an actor in the studio. Keeps a reference to the actor (which must outlive it) and
// the per-vertex fold coordinates computed from its rest pose. Render() is const and thread-safe;
// its inner loops run in parallel with TBB and give identical results for any thread count.
class StudioRenderer {
 public:
  StudioRenderer(const StudioOptions& options, const Actor& actor);
  ~StudioRenderer();

  // The view of `camera` with the actor in `pose`. `noise_key` selects the sensor noise (e.g. a
  // hash of camera and frame): the same inputs give identical images.
  StudioView Render(const Pose& pose, const Camera& camera, const CameraResponse& response,
                    uint64_t noise_key) const;

  const StudioOptions& options() const { return options_; }

  // Per-vertex fold amplitude and crease darkening of a pose (for tests and debugging).
  void FoldAmplitudes(const Pose& pose, std::vector<float>* amplitude,
                      std::vector<float>* crease) const;
  const ClothFolds& folds() const { return folds_; }

  struct Scratch;  // per-call buffers, pooled (no allocation in the steady state)

 private:
  std::unique_ptr<Scratch> AcquireScratch() const;
  void ReleaseScratch(std::unique_ptr<Scratch> scratch) const;

  StudioOptions options_;
  const Actor& actor_;
  ClothFolds folds_;
  // Per material: mip levels of the CV_8UC3 BGR texture (level 0 = full size; none = base colour).
  std::vector<std::vector<cv::Mat>> mips_;
  // Per face: texels of its material's level 0 per metre of rest surface (isotropic estimate).
  std::vector<float> face_texels_per_m_;
  // Per face: 1 for the actor's head facets, else 0.
  std::vector<uint8_t> face_is_head_;

  // Lookup tables: sRGB byte -> linear; linear [0, 1] -> display [0, 1]; x^specular_exponent on
  // [0, 1]; standard normal quantiles of 4096 equiprobable bins (the noise).
  std::vector<float> srgb_to_linear_;
  std::vector<float> linear_to_srgb_;
  std::vector<float> specular_power_;
  std::vector<float> normal_quantiles_;

  mutable std::mutex scratch_mutex_;
  mutable std::vector<std::unique_ptr<Scratch>> scratch_pool_;
};

}  // namespace vbc
