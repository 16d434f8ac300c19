#include "vbc/synthesis/synth_options.h"

#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

// InputError "FIELD VALUE must be in LO..HI" unless lo <= value <= hi.
void CheckRange(const char* field, int value, int lo, int hi) {
  if (value < lo || value > hi) VBC_THROW_INPUT("{} {} must be in {}..{}", field, value, lo, hi);
}

void CheckAtLeast(const char* field, int value, int lo) {
  if (value < lo) VBC_THROW_INPUT("{} {} must be >= {}", field, value, lo);
}

// The interval is closed; NaN fails.
void CheckInterval(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) VBC_THROW_INPUT("{} {} must be in [{}, {}]", field, value, lo, hi);
}

void CheckPositive(const char* field, double value) {
  if (!(value > 0)) VBC_THROW_INPUT("{} {} must be > 0", field, value);
}

}  // namespace

std::string ToString(SynthMode mode) {
  switch (mode) {
    case SynthMode::kFull: return "full";
    case SynthMode::kStatic: return "static";
    case SynthMode::kBestFrame: return "best-frame";
  }
  return "?";
}

SynthMode SynthModeFromString(const std::string& name) {
  if (name == "full") return SynthMode::kFull;
  if (name == "static") return SynthMode::kStatic;
  if (name == "best-frame" || name == "best_frame") return SynthMode::kBestFrame;
  VBC_THROW_INPUT("mode '{}': expected full, static or best-frame", name);
}

void SourceViewOptions::Check() const {
  CheckRange("sources.deghost_px", deghost_px, 0, 64);
  CheckPositive("sources.depth_edge_m", depth_edge_m);
  CheckRange("sources.mask_erode_px", mask_erode_px, 0, 64);
  CheckRange("sources.cache_mb", cache_mb, 0, 1 << 20);
}

Json SourceViewOptions::ToJson() const {
  return {{"deghost_px", deghost_px}, {"depth_edge_m", depth_edge_m}, {"mask_erode_px", mask_erode_px},
          {"cache_mb", cache_mb}};
}

void WarpOptions::Check() const {
  mls.Check();
  CheckAtLeast("warp.constraints_per_part", constraints_per_part, 3);
  CheckRange("warp.surface_px", surface_px, 0, 256);
  CheckPositive("warp.surface_depth_m", surface_depth_m);
  CheckRange("warp.boundary_blend_px", boundary_blend_px, 0, 64);
}

Json WarpOptions::ToJson() const {
  // Infinity (no refinement) as null: JSON has no infinity.
  const Json max_error = std::isfinite(mls.max_interpolation_error) ? Json(mls.max_interpolation_error) : Json(nullptr);
  return {{"mls", {{"kind", ToString(mls.kind)}, {"alpha", mls.alpha}, {"grid_step", mls.grid_step},
                   {"max_interpolation_error", max_error}}},
          {"constraints_per_part", constraints_per_part},
          {"surface_px", surface_px},
          {"surface_depth_m", surface_depth_m},
          {"boundary_blend_px", boundary_blend_px}};
}

void HeadOptions::Check() const { CheckInterval("head.face_share", face_share, 0, 1); }

Json HeadOptions::ToJson() const { return {{"enabled", enabled}, {"face_share", face_share}}; }

void BodyOptions::Check() const {
  CheckAtLeast("body.alternates", alternates, 0);
  CheckAtLeast("body.fill_cameras", fill_cameras, 0);
}

Json BodyOptions::ToJson() const {
  return {{"alternates", alternates}, {"fill_cameras", fill_cameras}, {"color_adjust", color_adjust}};
}

void StaticOptions::Check() const { CheckRange("f_static.vote", vote, 1, kMaxStaticVote); }

Json StaticOptions::ToJson() const { return {{"vote", vote}, {"poisson", poisson}}; }

void TransitionOptions::Check() const {}

Json TransitionOptions::ToJson() const { return {{"enabled", enabled}, {"flow", flow}}; }

void ColorMatchOptions::Check() const { CheckAtLeast("color_match.frames", frames, 1); }

Json ColorMatchOptions::ToJson() const { return {{"enabled", enabled}, {"frames", frames}}; }

void RelightOptions::Check() const {
  CheckRange("relight.lighting_frames", lighting_frames, 1, 1000);
  CheckInterval("relight.max_gain", max_gain, 1, 16);
}

Json RelightOptions::ToJson() const {
  return {{"enabled", enabled}, {"lighting_frames", lighting_frames}, {"per_part", per_part}, {"max_gain", max_gain},
          {"cache_file", cache_file.string()}};
}

void AlphaOptions::Check() const {
  CheckRange("alpha.band_px", band_px, 0, 32);
  CheckRange("alpha.band_inside_px", band_inside_px, 0, 32);
}

Json AlphaOptions::ToJson() const { return {{"band_px", band_px}, {"band_inside_px", band_inside_px}}; }

void ShadowOptions::Check() const {
  CheckRange("shadows.lights", lights, 0, 64);
  CheckInterval("shadows.strength", strength, 0, 1);
  CheckInterval("shadows.spread_deg", spread_deg, 0, 60);
}

Json ShadowOptions::ToJson() const {
  return {{"lights", lights}, {"strength", strength}, {"spread_deg", spread_deg}};
}

void SceneOptions::Check() const {
  if (!light_dir.allFinite() || !(light_dir.y() > 0.1 * light_dir.norm()))
    VBC_THROW_INPUT("scene.light_dir ({}, {}, {}) must point up (y > 0.1 of its length)", light_dir.x(), light_dir.y(),
                    light_dir.z());
}

Json SceneOptions::ToJson() const {
  return {{"light_dir", {light_dir.x(), light_dir.y(), light_dir.z()}},
          {"floor_y", floor_y},
          {"background_color", {background_color[0], background_color[1], background_color[2]}}};
}

void SynthOptions::Check() const {
  sources.Check();
  warp.Check();
  head.Check();
  body.Check();
  f_static.Check();
  transition.Check();
  color_match.Check();
  relight.Check();
  alpha.Check();
  shadows.Check();
  scene.Check();
  color_fit.Check();
  temporal_filter.Check();
}

Json SynthOptions::ToJson() const {
  return {{"mode", ToString(mode)},
          {"sources", sources.ToJson()},
          {"warp", warp.ToJson()},
          {"head", head.ToJson()},
          {"body", body.ToJson()},
          {"f_static", f_static.ToJson()},
          {"transition", transition.ToJson()},
          {"color_match", color_match.ToJson()},
          {"relight", relight.ToJson()},
          {"alpha", alpha.ToJson()},
          {"shadows", shadows.ToJson()},
          {"scene", scene.ToJson()},
          {"color_fit", color_fit.ToJson()},
          {"temporal_filter", temporal_filter.ToJson()},
          {"debug_layers", debug_layers}};
}

}  // namespace vbc
