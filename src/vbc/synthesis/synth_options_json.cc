#include "vbc/synthesis/synth_options_json.h"

#include <cmath>
#include <limits>

#include "vbc/util/json_fields.h"

namespace vbc {

namespace {

void ReadMls(JsonFieldReader& r, MlsOptions* o) {
  std::string kind = ToString(o->kind);
  r.Read("kind", &kind);
  try {
    o->kind = MlsKindFromString(kind);
  } catch (const InputError& e) {
    throw InputError(r.source(), "field '" + r.KeyPath("kind") + "'", e.what());
  }
  r.Read("alpha", &o->alpha);
  r.Read("grid_step", &o->grid_step);
  // null: refinement off (infinity, which JSON cannot hold).
  if (const auto it = r.object().find("max_interpolation_error"); it != r.object().end() && it->is_null()) {
    r.Skip("max_interpolation_error");
    o->max_interpolation_error = std::numeric_limits<double>::infinity();
  } else {
    r.Read("max_interpolation_error", &o->max_interpolation_error);
  }
}

void ReadColorFit(JsonFieldReader& r, ColorFitOptions* o) {
  r.Read("min_pixels", &o->min_pixels);
  r.Read("ridge_lambda", &o->ridge_lambda);
  std::string loss = ToString(o->loss);
  r.Read("loss", &loss);
  o->loss = ColorFitLossFromString(loss, r.source() + ": " + r.KeyPath("loss"));
  r.Read("robust_iterations", &o->robust_iterations);
  r.Read("robust_threshold_sigmas", &o->robust_threshold_sigmas);
  r.Read("min_robust_threshold", &o->min_robust_threshold);
}

void ReadTemporalFilter(JsonFieldReader& r, TemporalFilterOptions* o) {
  r.Read("radius", &o->radius);
  r.Read("dense_radius", &o->dense_radius);
  r.Read("sigma_frames", &o->sigma_frames);
  r.Read("sigma_color", &o->sigma_color);
  r.Read("depth_tolerance_m", &o->depth_tolerance_m);
  r.Read("shift_at_ends", &o->shift_at_ends);
  r.Read("detail_px", &o->detail_px);
}

void ReadScene(JsonFieldReader& r, SceneOptions* o) {
  r.ReadNumbers("light_dir", 3, o->light_dir.data());
  r.Read("floor_y", &o->floor_y);
  double bgr[3] = {static_cast<double>(o->background_color[0]), static_cast<double>(o->background_color[1]),
                   static_cast<double>(o->background_color[2])};
  r.ReadNumbers("background_color", 3, bgr);
  for (int i = 0; i < 3; ++i) {
    if (!(bgr[i] >= 0 && bgr[i] <= 255 && bgr[i] == std::floor(bgr[i])))
      throw InputError(r.source(), "field '" + r.KeyPath("background_color") + "'",
                       "expected three integers 0..255 (blue, green, red)");
    o->background_color[i] = static_cast<uint8_t>(bgr[i]);
  }
}

}  // namespace

SynthOptions SynthOptionsFromJson(const Json& json, const std::string& source, SynthOptions base) {
  SynthOptions o = std::move(base);
  JsonFieldReader r(json, "", source);
  r.Skip("mode");
  r.Object("sources", [&](JsonFieldReader& s) {
    s.Read("deghost_px", &o.sources.deghost_px);
    s.Read("depth_edge_m", &o.sources.depth_edge_m);
    s.Read("mask_erode_px", &o.sources.mask_erode_px);
    s.Read("cache_mb", &o.sources.cache_mb);
  });
  r.Object("warp", [&](JsonFieldReader& s) {
    s.Object("mls", [&](JsonFieldReader& m) { ReadMls(m, &o.warp.mls); });
    s.Read("constraints_per_part", &o.warp.constraints_per_part);
    s.Read("surface_px", &o.warp.surface_px);
    s.Read("surface_depth_m", &o.warp.surface_depth_m);
    s.Read("boundary_blend_px", &o.warp.boundary_blend_px);
  });
  r.Object("head", [&](JsonFieldReader& s) {
    s.Read("enabled", &o.head.enabled);
    s.Read("face_share", &o.head.face_share);
  });
  r.Object("body", [&](JsonFieldReader& s) {
    s.Read("alternates", &o.body.alternates);
    s.Read("fill_cameras", &o.body.fill_cameras);
    s.Read("color_adjust", &o.body.color_adjust);
  });
  r.Object("f_static", [&](JsonFieldReader& s) {
    s.Read("vote", &o.f_static.vote);
    s.Read("poisson", &o.f_static.poisson);
  });
  r.Object("transition", [&](JsonFieldReader& s) {
    s.Read("enabled", &o.transition.enabled);
    s.Read("flow", &o.transition.flow);
  });
  r.Object("color_match", [&](JsonFieldReader& s) {
    s.Read("enabled", &o.color_match.enabled);
    s.Read("frames", &o.color_match.frames);
  });
  r.Object("relight", [&](JsonFieldReader& s) {
    s.Read("enabled", &o.relight.enabled);
    s.Read("lighting_frames", &o.relight.lighting_frames);
    s.Read("per_part", &o.relight.per_part);
    s.Read("max_gain", &o.relight.max_gain);
    s.Skip("cache_file");  // where the command puts the cache, not a knob
  });
  r.Object("alpha", [&](JsonFieldReader& s) {
    s.Read("band_px", &o.alpha.band_px);
    s.Read("band_inside_px", &o.alpha.band_inside_px);
  });
  r.Object("shadows", [&](JsonFieldReader& s) {
    s.Read("lights", &o.shadows.lights);
    s.Read("strength", &o.shadows.strength);
    s.Read("spread_deg", &o.shadows.spread_deg);
  });
  r.Object("scene", [&](JsonFieldReader& s) { ReadScene(s, &o.scene); });
  r.Object("color_fit", [&](JsonFieldReader& s) { ReadColorFit(s, &o.color_fit); });
  r.Object("temporal_filter", [&](JsonFieldReader& s) { ReadTemporalFilter(s, &o.temporal_filter); });
  r.Read("debug_layers", &o.debug_layers);
  r.Finish();
  try {
    o.Check();
  } catch (const InputError& e) {
    throw InputError(source, "", e.what());
  }
  return o;
}

SceneOptionsGiven SceneGivenBy(const Json& json) {
  SceneOptionsGiven given;
  if (json.is_object() && json.contains("scene") && json["scene"].is_object()) {
    given.light_dir = json["scene"].contains("light_dir");
    given.background_color = json["scene"].contains("background_color");
  }
  return given;
}

Json ReadSynthOptionsJson(const std::filesystem::path& path) {
  const Json json = ReadJsonFile(path);
  if (json.is_object() && json.contains("options")) return json["options"];
  return json;
}

}  // namespace vbc
