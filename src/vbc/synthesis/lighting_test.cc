#include "vbc/synthesis/lighting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

// Irradiance of three coloured directional lights and an ambient term (Lambert, clamped): what a
// studio's lights give, and not exactly a quadratic of the normal.
Vec3f StudioIrradiance(const Vec3f& n) {
  const Vec3f dirs[3] = {Vec3f(0.55f, 0.75f, 0.60f).normalized(), Vec3f(-0.70f, 0.25f, 0.55f).normalized(),
                         Vec3f(-0.30f, 0.65f, -0.85f).normalized()};
  const Vec3f rgb[3] = {Vec3f(1.0f, 0.95f, 0.88f), Vec3f(0.30f, 0.32f, 0.35f), Vec3f(0.5f, 0.5f, 0.5f)};
  Vec3f e = Vec3f(0.27f, 0.27f, 0.28f);
  for (int l = 0; l < 3; ++l) e += std::max(0.0f, n.dot(dirs[l])) * rgb[l];
  return e;
}

// The mean of StudioIrradiance over the sphere (Monte Carlo, green channel).
float StudioIrradianceMean();

Vec3f RandomUnit(std::mt19937* rng) {
  std::normal_distribution<float> g;
  Vec3f v(g(*rng), g(*rng), g(*rng));
  return v.normalized();
}

float StudioIrradianceMean() {
  std::mt19937 rng(100);
  double sum = 0;
  constexpr int kN = 200000;
  for (int i = 0; i < kN; ++i) sum += StudioIrradiance(RandomUnit(&rng)).y();
  return static_cast<float>(sum / kN);
}

struct Scene {
  std::vector<LightingSample> samples;
  int vertices = 400, cameras = 6;
};

// Every vertex with a random albedo, seen `per_vertex` times with random normals by random
// cameras of random gain; `shadowed` of the samples darkened to 30% (self-shadows).
Scene MakeScene(int per_vertex, double shadowed, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  Scene s;
  std::vector<Vec3f> albedo(s.vertices), gain(s.cameras);
  for (Vec3f& a : albedo) a = Vec3f(0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng));
  for (Vec3f& g : gain) g = Vec3f(0.94f + 0.12f * u(rng), 0.94f + 0.12f * u(rng), 0.94f + 0.12f * u(rng));
  for (int v = 0; v < s.vertices; ++v) {
    for (int k = 0; k < per_vertex; ++k) {
      LightingSample x;
      x.vertex = v;
      x.camera = static_cast<int>(u(rng) * s.cameras) % s.cameras;
      x.normal = RandomUnit(&rng);
      x.rgb = gain[x.camera].cwiseProduct(albedo[v]).cwiseProduct(StudioIrradiance(x.normal));
      if (u(rng) < shadowed) x.rgb *= 0.3f;
      s.samples.push_back(x);
    }
  }
  return s;
}

// Root mean square relative error of the fitted gain between pairs of random normals, against
// the truth's (pairs whose true gain Gain would clamp are left out).
double GainError(const LightingModel& model, uint32_t seed) {
  std::mt19937 rng(seed);
  double sum = 0;
  int n = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3f a = RandomUnit(&rng), b = RandomUnit(&rng);
    const Vec3f truth = StudioIrradiance(a).cwiseQuotient(StudioIrradiance(b));
    if (truth.maxCoeff() > 2 || truth.minCoeff() < 0.5) continue;
    const Vec3f got = model.Gain(a, 1, b, 1);
    sum += (got - truth).cwiseQuotient(truth).squaredNorm() / 3;
    ++n;
  }
  return std::sqrt(sum / n);
}

// The same for a model that ignores the lighting (every gain 1): what there is to recover.
double FlatGainError(uint32_t seed) { return GainError(LightingModel(), seed); }

TEST(Lighting, FitRecoversTheStudiosIrradianceRatios) {
  const Scene scene = MakeScene(12, 0.0, 1);
  const LightingFit fit = FitLighting(scene.samples, scene.vertices, scene.cameras);
  ASSERT_TRUE(fit.model.valid());
  EXPECT_EQ(fit.vertices, scene.vertices);
  // The lighting explains most of the colours' variation: flat lighting leaves tens of percent,
  // the quadratic a few (the clamped cosines are not exactly quadratic).
  EXPECT_GT(fit.median_flat, 0.25);
  EXPECT_LT(fit.median_fitted, 0.08);
  // Gains between random normals: 11% RMS error, against 39% for no relighting.
  EXPECT_LT(GainError(fit.model, 2), 0.15);
  EXPECT_GT(FlatGainError(2), 0.3);
  // Typical ratios are much closer: the same normal gives 1 exactly; opposite sides of the key
  // light differ as the truth does.
  const Vec3f key = Vec3f(0.55f, 0.75f, 0.60f).normalized();
  EXPECT_NEAR(fit.model.Gain(key, 1, key, 1).x(), 1.0f, 1e-6f);
  const float truth = StudioIrradiance(key).x() / StudioIrradiance(Vec3f(-key.x(), key.y(), -key.z())).x();
  EXPECT_NEAR(fit.model.Gain(key, 1, Vec3f(-key.x(), key.y(), -key.z()), 1).x(), truth, 0.1f * truth);
}

TEST(Lighting, ShadowedSamplesDoNotBiasTheFit) {
  const Scene clean = MakeScene(12, 0.0, 3);
  const Scene shadowed = MakeScene(12, 0.15, 3);
  const LightingFit a = FitLighting(clean.samples, clean.vertices, clean.cameras);
  const LightingFit b = FitLighting(shadowed.samples, shadowed.vertices, shadowed.cameras);
  ASSERT_TRUE(a.model.valid() && b.model.valid());
  // Without the Huber weights 15% of samples at 30% would drag the fit; with them, the model
  // stays within a few percent of the clean one's.
  EXPECT_LT(GainError(b.model, 4), GainError(a.model, 4) + 0.06);
  LightingFitOptions plain;
  plain.huber = 1e6;  // least squares
  const LightingFit c = FitLighting(shadowed.samples, shadowed.vertices, shadowed.cameras, plain);
  EXPECT_GT(GainError(c.model, 4), GainError(b.model, 4));
}

TEST(Lighting, TooLittleDataGivesNoModelAndUnitGains) {
  Scene scene = MakeScene(2, 0.0, 5);  // below min_samples_per_vertex
  const LightingFit fit = FitLighting(scene.samples, scene.vertices, scene.cameras);
  EXPECT_FALSE(fit.model.valid());
  EXPECT_EQ(fit.vertices, 0);
  EXPECT_EQ(fit.model.Gain(Vec3f::UnitX(), 1, Vec3f::UnitY(), 1), Vec3f::Ones());
  // NaNs are ignored, not propagated.
  scene = MakeScene(12, 0.0, 6);
  for (size_t i = 0; i < scene.samples.size(); i += 7) scene.samples[i].rgb.x() = std::nanf("");
  const LightingFit with_nans = FitLighting(scene.samples, scene.vertices, scene.cameras);
  ASSERT_TRUE(with_nans.model.valid());
  EXPECT_LT(GainError(with_nans.model, 7), 0.15);
}

TEST(Lighting, JsonRoundTripAndBadInput) {
  const Scene scene = MakeScene(12, 0.0, 8);
  const LightingModel model = FitLighting(scene.samples, scene.vertices, scene.cameras).model;
  const LightingModel back = LightingModel::FromJson(model.ToJson(), "lighting.json");
  for (int j = 0; j < LightingModel::kNumBasis; ++j) EXPECT_EQ(back.coefficients()[j], model.coefficients()[j]);
  EXPECT_THROW(LightingModel::FromJson(Json::object(), "lighting.json"), InputError);
  Json bad = model.ToJson();
  bad["coefficients_rgb"][0] = {-1, 0, 0};
  EXPECT_THROW(LightingModel::FromJson(bad, "lighting.json"), InputError);
}

// Two body parts lit differently (the second as if by the key light from the other side, as a
// material the whole-body model misses would look): fitted per part, each part's irradiance
// ratios come out nearly as well as a single part's do; one lighting for both gets the second
// part's wrong. The per-part model survives its JSON round trip.
TEST(Lighting, PerPartFitRecoversEachPartsLighting) {
  auto other = [](const Vec3f& n) { return StudioIrradiance(Vec3f(-n.x(), n.y(), n.z())); };
  Scene scene = MakeScene(12, 0.0, 7);
  for (LightingSample& x : scene.samples) {
    x.part = x.vertex % 2;
    if (x.part == 1) x.rgb = x.rgb.cwiseQuotient(StudioIrradiance(x.normal)).cwiseProduct(other(x.normal));
  }
  // RMS relative error of a part's irradiance ratios between random normals (part 1's by default).
  auto part_error = [&](const LightingModel& model, int part = 1) {
    std::mt19937 rng(3);
    double sum = 0;
    int n = 0;
    for (int i = 0; i < 4000; ++i) {
      const Vec3f a = RandomUnit(&rng), b = RandomUnit(&rng);
      const Vec3f truth = part == 1 ? Vec3f(other(a).cwiseQuotient(other(b)))
                                    : Vec3f(StudioIrradiance(a).cwiseQuotient(StudioIrradiance(b)));
      if (truth.maxCoeff() > 2 || truth.minCoeff() < 0.5) continue;
      const Vec3f got = model.Irradiance(a, 1, part).cwiseQuotient(model.Irradiance(b, 1, part));
      sum += (got - truth).cwiseQuotient(truth).squaredNorm() / 3;
      ++n;
    }
    return std::sqrt(sum / n);
  };
  LightingFitOptions per_part;
  per_part.per_part = true;
  LightingFitOptions free_parts = per_part;
  free_parts.part_ridge = 0;
  const LightingFit whole = FitLighting(scene.samples, scene.vertices, scene.cameras);
  const LightingFit parts = FitLighting(scene.samples, scene.vertices, scene.cameras, per_part);
  const LightingFit free = FitLighting(scene.samples, scene.vertices, scene.cameras, free_parts);
  ASSERT_TRUE(whole.model.valid() && parts.model.valid() && free.model.valid());
  EXPECT_EQ(whole.model.num_parts(), 0);
  ASSERT_EQ(parts.model.num_parts(), 2);
  const double e_whole = part_error(whole.model), e_parts = part_error(parts.model), e_free = part_error(free.model);
  std::cout << "part 1's irradiance ratios, RMS relative error: one lighting " << e_whole << ", per part " << e_parts
            << " (without the ridge " << e_free << "); residual " << whole.median_fitted << " -> " << parts.median_fitted
            << "\n";
  // Without the ridge, as well as one part alone (FitRecoversTheStudiosIrradianceRatios); the
  // default ridge keeps part of the way toward the whole body's.
  EXPECT_LT(e_free, 0.15);
  EXPECT_LT(e_free, e_parts);
  EXPECT_LT(e_parts, 0.8 * e_whole);
  EXPECT_LT(parts.median_fitted, whole.median_fitted);
  // Part 0 keeps the studio's lighting; a part the model has none for takes the whole body's.
  EXPECT_LT(part_error(parts.model, 0), 0.15);
  EXPECT_LT(part_error(parts.model, 0), 0.8 * part_error(whole.model, 0));
  const Vec3f n = Vec3f(0.3f, 0.5f, 0.8f).normalized();
  EXPECT_EQ(parts.model.Irradiance(n, 1, 5), parts.model.Irradiance(n, 1, -1));
  const LightingModel back = LightingModel::FromJson(parts.model.ToJson(), "lighting.json");
  ASSERT_EQ(back.num_parts(), 2);
  for (int p = -1; p < 2; ++p) EXPECT_LT((back.Irradiance(n, 0.5f, p) - parts.model.Irradiance(n, 0.5f, p)).norm(), 1e-5f);
  Json bad = parts.model.ToJson();
  bad["part_shadow_rgb"].erase(0);
  EXPECT_THROW(LightingModel::FromJson(bad, "lighting.json"), InputError);
}

TEST(Lighting, FitRecoversSelfShadowsAndCameraResponses) {
  // The key light (the first of StudioIrradiance's) blocked where a sample's visibility is 0:
  // a fifth of the samples are shadowed, by a random amount. Cameras have known gains.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(0, 1);
  const Vec3f key = Vec3f(0.55f, 0.75f, 0.60f).normalized();
  const Vec3f key_rgb(1.0f, 0.95f, 0.88f);
  const int vertices = 400, cameras = 4;
  const Vec3f camera_gain[cameras] = {Vec3f(1.1f, 1, 0.9f), Vec3f(0.9f, 1, 1.1f), Vec3f(1, 1.05f, 1), Vec3f(1, 0.95f, 1)};
  std::vector<Vec3f> albedo(vertices);
  for (Vec3f& a : albedo) a = Vec3f(0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng), 0.1f + 0.8f * u(rng));
  std::vector<LightingSample> samples;
  for (int v = 0; v < vertices; ++v) {
    for (int k = 0; k < 16; ++k) {
      LightingSample s;
      s.vertex = v;
      s.camera = k % cameras;
      s.normal = RandomUnit(&rng);
      s.visibility = u(rng) < 0.2f ? u(rng) : 1.0f;
      const Vec3f e = StudioIrradiance(s.normal) - (1 - s.visibility) * std::max(0.0f, s.normal.dot(key)) * key_rgb;
      s.rgb = camera_gain[s.camera].cwiseProduct(albedo[v]).cwiseProduct(e);
      samples.push_back(s);
    }
  }
  const LightingFit with = FitLighting(samples, vertices, cameras, {}, key);
  const LightingFit without = FitLighting(samples, vertices, cameras);
  ASSERT_TRUE(with.model.valid() && with.model.has_shadow_term());
  EXPECT_FALSE(without.model.has_shadow_term());
  // The shadow's coefficient takes the key light's colour off (up to the model's scale).
  const Vec3f s = with.model.shadow_coefficient() / with.model.coefficients()[0].mean();
  const float scale = 1 / StudioIrradianceMean();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s[c], -key_rgb[c] * scale, 0.15f * key_rgb[c] * scale);
  // Lit to shadowed at the key's own normal: near the truth's 0.25 (the quadratic is not exact
  // there); without the term the fit cannot tell them apart (1).
  const float lit = StudioIrradiance(key).y(), shadowed = lit - key_rgb.y();
  EXPECT_NEAR(with.model.Gain(key, 0, key, 1, -1, 8).y(), shadowed / lit, 0.1f);
  EXPECT_FLOAT_EQ(without.model.Gain(key, 0, key, 1, -1, 8).y(), 1.0f);
  EXPECT_LT(with.median_fitted, without.median_fitted);
  // Camera gains: ratios between cameras as planted (the mean is 1, not each gain).
  const std::vector<Vec3f>& g = with.model.camera_gains();
  ASSERT_EQ(g.size(), static_cast<size_t>(cameras));
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g[0][c] / g[1][c], camera_gain[0][c] / camera_gain[1][c], 0.02);
  // Gain with a camera divides its response out.
  const Vec3f n = Vec3f::UnitY();
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(with.model.Gain(n, 1, n, 1, 0)[c], 1 / g[0][c], 1e-5);
}

TEST(Lighting, GainsApplyInLinearLight) {
  // Doubling linear light: mid-grey 128 (linear 0.216) becomes linear 0.432, display 175.
  const cv::Vec3b g = ApplyGain(cv::Vec3b(128, 128, 128), Vec3f(2, 2, 2));
  EXPECT_NEAR(g[0], 175, 1);
  // Per channel, RGB gains on BGR pixels.
  const cv::Vec3b c = ApplyGain(cv::Vec3b(100, 100, 100), Vec3f(1, 1, 0.5f));
  EXPECT_LT(c[0], 100);
  EXPECT_EQ(c[1], 100);
  EXPECT_EQ(c[2], 100);
  for (int v = 0; v < 256; ++v) EXPECT_EQ(LinearToSrgbByte(SrgbByteToLinear(static_cast<uint8_t>(v))), v);
  const cv::Vec3f f = ApplyGain(cv::Vec3f(128.f, 60.f, 250.f), Vec3f(1, 1, 1));
  EXPECT_NEAR(f[0], 128, 0.01);
  EXPECT_NEAR(f[1], 60, 0.01);
  EXPECT_NEAR(f[2], 250, 0.01);
}

}  // namespace
}  // namespace vbc
