// SynthOptionsFromJson is the inverse of SynthOptions::ToJson, reads partial files, and names
// the file and the key of every bad entry.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vbc/synthesis/synth_options_json.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

// Every field away from its default.
SynthOptions Changed() {
  SynthOptions o;
  o.sources.deghost_px = 7;
  o.sources.depth_edge_m = 0.05;
  o.sources.mask_erode_px = 3;
  o.sources.cache_mb = 64;
  o.warp.mls.kind = MlsKind::kSimilarity;
  o.warp.mls.alpha = 1.5;
  o.warp.mls.grid_step = 4;
  o.warp.mls.max_interpolation_error = 0.5;
  o.warp.constraints_per_part = 50;
  o.warp.surface_px = 12;
  o.warp.surface_depth_m = 0.02;
  o.warp.boundary_blend_px = 4;
  o.head.enabled = false;
  o.head.face_share = 0.3;
  o.body.alternates = 1;
  o.body.fill_cameras = 2;
  o.body.color_adjust = false;
  o.f_static.vote = 2;
  o.f_static.poisson = false;
  o.transition.enabled = false;
  o.transition.flow = true;
  o.color_match.enabled = false;
  o.color_match.frames = 6;
  o.relight.enabled = false;
  o.relight.lighting_frames = 3;
  o.relight.per_part = false;
  o.relight.max_gain = 3;
  o.alpha.band_px = 2;
  o.alpha.band_inside_px = 1;
  o.shadows.lights = 4;
  o.shadows.strength = 0.5;
  o.shadows.spread_deg = 5;
  o.scene.light_dir = Vec3d(0.1, 0.9, -0.2);
  o.scene.floor_y = 0.01;
  o.scene.background_color = {1, 2, 3};
  o.color_fit.min_pixels = 50;
  o.color_fit.ridge_lambda = 0.5;
  o.color_fit.loss = ColorFitLoss::kTukey;
  o.color_fit.robust_iterations = 2;
  o.color_fit.robust_threshold_sigmas = 3;
  o.color_fit.min_robust_threshold = 2;
  o.temporal_filter.radius = 5;
  o.temporal_filter.dense_radius = 2;
  o.temporal_filter.sigma_frames = 4;
  o.temporal_filter.sigma_color = 30;
  o.temporal_filter.depth_tolerance_m = 0.03;
  o.temporal_filter.shift_at_ends = false;
  o.debug_layers = true;
  return o;
}

TEST(SynthOptionsJson, ReadsBackWhatToJsonWrites) {
  const SynthOptions changed = Changed();
  const Json written = changed.ToJson();
  EXPECT_NE(written, SynthOptions{}.ToJson());
  EXPECT_EQ(SynthOptionsFromJson(written, "summary.json").ToJson(), written);
  // Through text, as a file holds it.
  EXPECT_EQ(SynthOptionsFromJson(Json::parse(written.dump()), "summary.json").ToJson(), written);
  // Refinement off: infinity, written as null.
  SynthOptions plain;
  plain.warp.mls.max_interpolation_error = std::numeric_limits<double>::infinity();
  const Json off = Json::parse(plain.ToJson().dump());
  EXPECT_TRUE(off["warp"]["mls"]["max_interpolation_error"].is_null());
  EXPECT_TRUE(std::isinf(SynthOptionsFromJson(off, "o.json").warp.mls.max_interpolation_error));
}

TEST(SynthOptionsJson, KeysAbsentKeepTheirValues) {
  const Json part = Json::parse(R"({"warp": {"surface_px": 4}, "temporal_filter": {"radius": 0}})");
  const SynthOptions read = SynthOptionsFromJson(part, "o.json");
  SynthOptions expected;
  expected.warp.surface_px = 4;
  expected.temporal_filter.radius = 0;
  EXPECT_EQ(read.ToJson(), expected.ToJson());
  // Over another base: only the keys given change.
  EXPECT_EQ(SynthOptionsFromJson(Json::object(), "o.json", Changed()).ToJson(), Changed().ToJson());
}

TEST(SynthOptionsJson, BadEntriesNameTheFileAndTheKey) {
  const auto message = [](const char* text) {
    return testing::InputErrorMessage([&] { SynthOptionsFromJson(Json::parse(text), "my_options.json"); });
  };
  for (const auto& [text, key] : std::vector<std::pair<const char*, const char*>>{
           {R"({"warp": {"surface_pxx": 4}})", "warp.surface_pxx"},         // misspelt
           {R"({"shadow": {"lights": 4}})", "shadow"},                      // unknown section
           {R"({"body": {"alternates": "2"}})", "body.alternates"},         // a string
           {R"({"body": {"alternates": 2.5}})", "body.alternates"},         // not integral
           {R"({"warp": {"mls": {"alpha": true}}})", "warp.mls.alpha"},
           {R"({"warp": {"mls": {"kind": "bent"}}})", "bent"},
           {R"({"sources": {"deghost_px": 70}})", "sources.deghost_px"},    // out of range (Check)
           {R"({"scene": {"light_dir": [1, 0]}})", "scene.light_dir"},
           {R"({"scene": {"background_color": [0, 0, 300]}})", "scene.background_color"},
           {R"({"warp": 3})", "warp"},
           {R"([1, 2])", "object"},
       }) {
    const std::string m = message(text);
    EXPECT_NE(m.find("my_options.json"), std::string::npos) << text << ": " << m;
    EXPECT_NE(m.find(key), std::string::npos) << text << ": " << m;
  }
}

TEST(SynthOptionsJson, ASummaryGivesItsOptions) {
  const std::filesystem::path dir = testing::TempDir("synth_options_json");
  const Json options = Changed().ToJson();
  WriteJsonFile(dir / "summary.json", Json{{"written_by", "vbc synth"}, {"frames", 3}, {"options", options}});
  WriteJsonFile(dir / "options.json", options);
  EXPECT_EQ(ReadSynthOptionsJson(dir / "summary.json"), options);
  EXPECT_EQ(ReadSynthOptionsJson(dir / "options.json"), options);
}

}  // namespace
}  // namespace vbc
