#include "vbc/synthesis/lighting.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

constexpr int kLinearTableSize = 65536;

struct SrgbTables {
  std::array<float, 256> to_linear;
  std::array<uint8_t, kLinearTableSize + 1> to_srgb;
  SrgbTables() {
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0;
      to_linear[i] = static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
    }
    for (int i = 0; i <= kLinearTableSize; ++i) {
      const double l = static_cast<double>(i) / kLinearTableSize;
      const double s = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
      to_srgb[i] = static_cast<uint8_t>(std::clamp(std::lround(255 * s), 0L, 255L));
    }
  }
};

const SrgbTables& Tables() {
  static const SrgbTables tables;
  return tables;
}

// Display value in [0, 255] (not rounded) to linear, interpolating between the bytes' values
// (within 0.1% of the curve), and back, interpolating a table over linear [0, 1].
float SrgbFloatToLinear(float value) {
  const SrgbTables& t = Tables();
  const float v = std::clamp(value, 0.0f, 255.0f);
  const int i = std::min(static_cast<int>(v), 254);
  const float f = v - i;
  return t.to_linear[i] + f * (t.to_linear[i + 1] - t.to_linear[i]);
}

// 4096 intervals (16 KiB, cache-resident): within 0.01 levels of the curve above its linear
// segment, which is computed exactly. Built once at start-up, so the lookups below (taken per
// relit filter tap) need no guard.
constexpr int kSrgbFloatTableSize = 4096;
const std::vector<float> kSrgbFloatTable = [] {
  std::vector<float> v(kSrgbFloatTableSize + 2);
  for (int i = 0; i <= kSrgbFloatTableSize + 1; ++i) {
    const double l = std::min(1.0, static_cast<double>(i) / kSrgbFloatTableSize);
    v[i] = static_cast<float>(255 * (l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055));
  }
  return v;
}();

float LinearToSrgbFloat(float linear) {
  if (!(linear > 0)) return 0;
  if (linear >= 1) return 255;
  if (linear < 0.0031308f) return 255 * 12.92f * linear;
  const float x = linear * kSrgbFloatTableSize;
  const int i = static_cast<int>(x);
  return kSrgbFloatTable[i] + (x - i) * (kSrgbFloatTable[i + 1] - kSrgbFloatTable[i]);
}

}  // namespace

float SrgbByteToLinear(uint8_t value) { return Tables().to_linear[value]; }

uint8_t LinearToSrgbByte(float linear) {
  if (!(linear > 0)) return 0;
  if (linear >= 1) return 255;
  return Tables().to_srgb[static_cast<int>(linear * kLinearTableSize + 0.5f)];
}

cv::Vec3b ApplyGain(const cv::Vec3b& bgr, const Vec3f& gain_rgb) {
  const SrgbTables& t = Tables();
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) out[c] = LinearToSrgbByte(t.to_linear[bgr[c]] * gain_rgb[2 - c]);
  return out;
}

cv::Vec3f ApplyGain(const cv::Vec3f& bgr, const Vec3f& gain_rgb) {
  cv::Vec3f out;
  for (int c = 0; c < 3; ++c) out[c] = LinearToSrgbFloat(SrgbFloatToLinear(bgr[c]) * gain_rgb[2 - c]);
  return out;
}

// ---- LightingModel ------------------------------------------------------------------------

std::array<float, LightingModel::kNumBasis> LightingModel::Basis(const Vec3f& n) {
  const float x = n.x(), y = n.y(), z = n.z();
  return {1.0f, x, y, z, x * y, y * z, x * z, x * x - y * y, 3 * z * z - 1};
}

LightingModel::LightingModel(const std::array<Vec3f, kNumBasis>& coefficients, const Vec3f& shadow,
                             const Vec3f& to_light)
    : coefficients_(coefficients), shadow_(shadow) {
  // Every basis function but the first averages to 0 over the sphere: the first coefficient is
  // the mean irradiance.
  const Vec3f& mean = coefficients_[0];
  valid_ = mean.allFinite() && mean.minCoeff() > 0 && shadow_.allFinite() && to_light.allFinite();
  for (const Vec3f& c : coefficients_) valid_ = valid_ && c.allFinite();
  if (shadow_ != Vec3f::Zero()) {
    valid_ = valid_ && to_light.norm() > 0;
    if (valid_) to_light_ = to_light.normalized();
  }
  floor_ = valid_ ? 0.05f * mean.minCoeff() : 0;
}

Vec3f LightingModel::Irradiance(const Vec3f& normal, float visibility, int part) const {
  const bool own = part >= 0 && part < num_parts();
  const std::array<Vec3f, kNumBasis>& coefficients = own ? part_coefficients_[part] : coefficients_;
  const Vec3f& shadow = own ? part_shadow_[part] : shadow_;
  const float len = normal.norm();
  const Vec3f n = len > 0 ? Vec3f(normal / len) : Vec3f::UnitZ();
  const std::array<float, kNumBasis> b = Basis(n);
  Vec3f e = Vec3f::Zero();
  for (int j = 0; j < kNumBasis; ++j) e += b[j] * coefficients[j];
  if (shadow != Vec3f::Zero()) e += ((1 - std::clamp(visibility, 0.0f, 1.0f)) * std::max(0.0f, n.dot(to_light_))) * shadow;
  return e.cwiseMax(Vec3f::Constant(floor_));
}

void LightingModel::set_part_lighting(std::vector<std::array<Vec3f, kNumBasis>> coefficients, std::vector<Vec3f> shadow) {
  if (coefficients.size() != shadow.size())
    VBC_THROW_INPUT("per-part lighting: {} parts' coefficients but {} shadow coefficients", coefficients.size(), shadow.size());
  for (size_t p = 0; p < coefficients.size(); ++p) {
    bool ok = coefficients[p][0].allFinite() && coefficients[p][0].minCoeff() > 0 && shadow[p].allFinite();
    for (const Vec3f& c : coefficients[p]) ok = ok && c.allFinite();
    if (!ok) VBC_THROW_INPUT("per-part lighting of part {}: mean irradiance must be positive and finite", p);
  }
  part_coefficients_ = std::move(coefficients);
  part_shadow_ = std::move(shadow);
}

Vec3f LightingModel::Gain(const Vec3f& to, float to_visibility, const Vec3f& from, float from_visibility, int camera,
                          float max_gain) const {
  if (!valid_) return Vec3f::Ones();
  return GainOf(Irradiance(to, to_visibility), Irradiance(from, from_visibility), camera, max_gain);
}

Vec3f LightingModel::GainOf(const Vec3f& to_irradiance, const Vec3f& from_irradiance, int camera, float max_gain) const {
  if (!valid_) return Vec3f::Ones();
  const Vec3f floor = Vec3f::Constant(floor_);
  Vec3f g = to_irradiance.cwiseMax(floor).cwiseQuotient(from_irradiance.cwiseMax(floor));
  if (camera >= 0 && camera < static_cast<int>(camera_gains_.size())) g = g.cwiseQuotient(camera_gains_[camera]);
  return g.cwiseMax(Vec3f::Constant(1 / max_gain)).cwiseMin(Vec3f::Constant(max_gain));
}

Json LightingModel::ToJson() const {
  auto triples = [](const auto& vectors) {
    Json a = Json::array();
    for (const Vec3f& v : vectors) a.push_back({v.x(), v.y(), v.z()});
    return a;
  };
  Json j = {{"basis", "1, x, y, z, xy, yz, xz, x^2-y^2, 3z^2-1 of the unit world normal"},
            {"coefficients_rgb", triples(coefficients_)},
            {"shadow_rgb", {shadow_.x(), shadow_.y(), shadow_.z()}},
            {"to_light", {to_light_.x(), to_light_.y(), to_light_.z()}},
            {"camera_gains_rgb", triples(camera_gains_)}};
  if (num_parts() > 0) {
    Json parts = Json::array();
    for (const auto& c : part_coefficients_) parts.push_back(triples(c));
    j["part_coefficients_rgb"] = parts;
    j["part_shadow_rgb"] = triples(part_shadow_);
  }
  return j;
}

LightingModel LightingModel::FromJson(const Json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("coefficients_rgb") || !json["coefficients_rgb"].is_array() ||
      json["coefficients_rgb"].size() != kNumBasis)
    throw InputError(source, "coefficients_rgb", fmt::format("must be an array of {} RGB triples", kNumBasis));
  auto triple_of = [&](const Json& v, const std::string& field) {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      throw InputError(source, field, "must be three numbers");
    return Vec3f(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
  };
  std::array<Vec3f, kNumBasis> c;
  for (int j = 0; j < kNumBasis; ++j) c[j] = triple_of(json["coefficients_rgb"][j], fmt::format("coefficients_rgb[{}]", j));
  auto triple = [&](const char* key, const Vec3f& fallback) {
    return json.contains(key) ? triple_of(json[key], key) : fallback;
  };
  LightingModel model(c, triple("shadow_rgb", Vec3f::Zero()), triple("to_light", Vec3f::UnitY()));
  if (json.contains("part_coefficients_rgb") || json.contains("part_shadow_rgb")) {
    const Json& pc = json.value("part_coefficients_rgb", Json());
    const Json& ps = json.value("part_shadow_rgb", Json());
    if (!pc.is_array() || !ps.is_array() || pc.size() != ps.size())
      throw InputError(source, "part_coefficients_rgb", "must be an array per part, as long as part_shadow_rgb");
    std::vector<std::array<Vec3f, kNumBasis>> coefficients(pc.size());
    std::vector<Vec3f> shadow(ps.size());
    for (size_t p = 0; p < pc.size(); ++p) {
      if (!pc[p].is_array() || pc[p].size() != kNumBasis)
        throw InputError(source, fmt::format("part_coefficients_rgb[{}]", p), fmt::format("must be {} RGB triples", kNumBasis));
      for (int k = 0; k < kNumBasis; ++k) coefficients[p][k] = triple_of(pc[p][k], fmt::format("part_coefficients_rgb[{}][{}]", p, k));
      shadow[p] = triple_of(ps[p], fmt::format("part_shadow_rgb[{}]", p));
    }
    try {
      model.set_part_lighting(std::move(coefficients), std::move(shadow));
    } catch (const InputError& e) {
      throw InputError(source, "part_coefficients_rgb", e.what());
    }
  }
  if (json.contains("camera_gains_rgb")) {
    const Json& g = json["camera_gains_rgb"];
    if (!g.is_array()) throw InputError(source, "camera_gains_rgb", "must be an array of RGB triples");
    std::vector<Vec3f> gains;
    for (size_t i = 0; i < g.size(); ++i) {
      const Json& v = g[i];
      if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number() ||
          !(v[0].get<float>() > 0 && v[1].get<float>() > 0 && v[2].get<float>() > 0))
        throw InputError(source, fmt::format("camera_gains_rgb[{}]", i), "must be three positive numbers");
      gains.emplace_back(v[0].get<float>(), v[1].get<float>(), v[2].get<float>());
    }
    model.set_camera_gains(std::move(gains));
  }
  if (!model.valid())
    throw InputError(source, "coefficients_rgb", "not a lighting model (mean irradiance must be positive and finite)");
  return model;
}

// ---- Fitting ------------------------------------------------------------------------------

void LightingFitOptions::Check() const {
  if (iterations < 1 || iterations > 1000) VBC_THROW_INPUT("lighting fit iterations {} must be in [1, 1000]", iterations);
  if (!(huber > 0)) VBC_THROW_INPUT("lighting fit huber {} must be > 0", huber);
  if (min_samples_per_vertex < 2) VBC_THROW_INPUT("lighting fit min_samples_per_vertex {} must be >= 2", min_samples_per_vertex);
  if (min_vertices < 1) VBC_THROW_INPUT("lighting fit min_vertices {} must be >= 1", min_vertices);
  if (!(part_ridge >= 0)) VBC_THROW_INPUT("lighting fit part_ridge {} must be >= 0", part_ridge);
  if (min_part_samples < 1) VBC_THROW_INPUT("lighting fit min_part_samples {} must be >= 1", min_part_samples);
}

Json LightingFit::ToJson() const {
  Json j = {{"samples", samples}, {"vertices", vertices}, {"median_relative_residual_flat", median_flat},
            {"median_relative_residual_fitted", median_fitted}, {"valid", model.valid()}};
  if (model.valid()) j["model"] = model.ToJson();
  return j;
}

LightingFit FitLighting(const std::vector<LightingSample>& all_samples, int num_vertices, int num_cameras,
                        const LightingFitOptions& options, const Vec3f& to_light) {
  options.Check();
  // The quadratic's basis, and the self-shadow term when there is a main light.
  const bool shadow_term = to_light.norm() > 0;
  const Vec3f l = shadow_term ? Vec3f(to_light.normalized()) : Vec3f::UnitY();
  constexpr int K = LightingModel::kNumBasis + 1;
  LightingFit fit;
  // Samples of vertices seen often enough, with usable colours.
  std::vector<int> count(num_vertices, 0);
  for (const LightingSample& s : all_samples) {
    VBC_CHECK(s.vertex >= 0 && s.vertex < num_vertices && s.camera >= 0 && s.camera < num_cameras);
    if (s.rgb.allFinite() && s.normal.allFinite() && s.rgb.minCoeff() > 0.002f) ++count[s.vertex];
  }
  std::vector<const LightingSample*> samples;
  for (const LightingSample& s : all_samples) {
    if (count[s.vertex] >= options.min_samples_per_vertex && s.rgb.allFinite() && s.normal.allFinite() &&
        s.rgb.minCoeff() > 0.002f)
      samples.push_back(&s);
  }
  for (int v = 0; v < num_vertices; ++v) fit.vertices += count[v] >= options.min_samples_per_vertex;
  fit.samples = static_cast<int>(samples.size());
  if (fit.vertices < options.min_vertices) return fit;

  const size_t n = samples.size();
  std::vector<std::array<float, K>> basis(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3f nn = samples[i]->normal.normalized();
    const std::array<float, LightingModel::kNumBasis> b = LightingModel::Basis(nn);
    std::copy(b.begin(), b.end(), basis[i].begin());
    basis[i][K - 1] = shadow_term ? (1 - std::clamp(samples[i]->visibility, 0.0f, 1.0f)) * std::max(0.0f, nn.dot(l)) : 0;
  }
  std::vector<Vec3f> albedo(num_vertices, Vec3f::Zero()), gain(num_cameras, Vec3f::Ones());
  // The whole body's coefficients, and each part's (per_part; parts are the samples' `part`).
  int num_parts = 0;
  if (options.per_part) {
    for (const LightingSample* x : samples) num_parts = std::max(num_parts, x->part + 1);
  }
  auto part_of = [&](size_t i) { return num_parts > 0 ? samples[i]->part : -1; };
  std::array<Vec3f, K> beta{};
  beta[0] = Vec3f::Ones();
  std::vector<std::array<Vec3f, K>> part_beta(num_parts, beta);
  // The coefficients sample i's irradiance takes.
  auto beta_of = [&](size_t i) -> const std::array<Vec3f, K>& {
    const int p = part_of(i);
    return p >= 0 ? part_beta[p] : beta;
  };
  std::vector<float> weight(n, 1.0f);
  std::vector<Vec3f> irradiance(n, Vec3f::Ones());

  // Per group (vertex or camera), the least-squares factor sum w y m / sum w m^2 per channel,
  // with m the product of the model's other factors; groups without samples keep theirs.
  // Returns which groups had samples.
  auto fit_factor = [&](auto group_of, auto others_of, std::vector<Vec3f>* factor) {
    const size_t groups = factor->size();
    std::vector<Vec3f> num(groups, Vec3f::Zero()), den(groups, Vec3f::Zero());
    for (size_t i = 0; i < n; ++i) {
      const Vec3f m = others_of(i);
      num[group_of(i)] += weight[i] * samples[i]->rgb.cwiseProduct(m);
      den[group_of(i)] += weight[i] * m.cwiseProduct(m);
    }
    std::vector<bool> seen(groups, false);
    for (size_t g = 0; g < groups; ++g) {
      if (!(den[g].minCoeff() > 0)) continue;
      (*factor)[g] = num[g].cwiseQuotient(den[g]);
      seen[g] = true;
    }
    return seen;
  };
  auto update_albedo = [&] {
    fit_factor([&](size_t i) { return samples[i]->vertex; },
               [&](size_t i) { return Vec3f(gain[samples[i]->camera].cwiseProduct(irradiance[i])); }, &albedo);
  };
  auto update_gain = [&] {
    const std::vector<bool> seen =
        fit_factor([&](size_t i) { return samples[i]->camera; },
                   [&](size_t i) { return Vec3f(albedo[samples[i]->vertex].cwiseProduct(irradiance[i])); }, &gain);
    // Gains average to 1: the common scale belongs to the albedos.
    Vec3f mean = Vec3f::Zero();
    int count = 0;
    for (int c = 0; c < num_cameras; ++c) {
      if (seen[c]) mean += gain[c], ++count;
    }
    if (count > 0) {
      mean /= count;
      for (Vec3f& g : gain) g = g.cwiseQuotient(mean);
    }
  };
  // The quadratic (and shadow term) per channel: the whole body's by least squares, then each
  // part's with a ridge toward it.
  auto update_beta = [&] {
    using Mat = Eigen::Matrix<double, K, K>;
    using Vec = Eigen::Matrix<double, K, 1>;
    auto solve = [&](Mat ata, const Vec& atb) {
      ata.diagonal().array() += 1e-9 * std::max(1.0, ata.trace());
      if (!shadow_term) ata(K - 1, K - 1) += 1;  // the shadow column is 0: its coefficient stays 0
      return Vec(ata.ldlt().solve(atb));
    };
    for (int k = 0; k < 3; ++k) {
      // Normal equations per part (the last entry: samples without a part).
      std::vector<Mat> ata(num_parts + 1, Mat::Zero());
      std::vector<Vec> atb(num_parts + 1, Vec::Zero());
      std::vector<int> count(num_parts + 1, 0);
      for (size_t i = 0; i < n; ++i) {
        const int p = part_of(i) >= 0 ? part_of(i) : num_parts;
        const double s = gain[samples[i]->camera][k] * albedo[samples[i]->vertex][k];
        Vec row;
        for (int j = 0; j < K; ++j) row[j] = s * basis[i][j];
        ata[p].noalias() += weight[i] * row * row.transpose();
        atb[p].noalias() += weight[i] * samples[i]->rgb[k] * row;
        ++count[p];
      }
      Mat all = Mat::Zero();
      Vec all_b = Vec::Zero();
      for (int p = 0; p <= num_parts; ++p) all += ata[p], all_b += atb[p];
      const Vec body = solve(all, all_b);
      for (int j = 0; j < K; ++j) beta[j][k] = static_cast<float>(body[j]);
      for (int p = 0; p < num_parts; ++p) {
        Vec b = body;
        if (count[p] >= options.min_part_samples) {
          const double lambda = options.part_ridge * ata[p].trace() / K;
          Mat m = ata[p];
          m.diagonal().array() += lambda;
          b = solve(m, atb[p] + lambda * body);
        }
        for (int j = 0; j < K; ++j) part_beta[p][j][k] = static_cast<float>(b[j]);
      }
    }
    // The mean irradiance's average over channels is 1 (the scale again belongs to the albedos).
    auto normalize = [](std::array<Vec3f, K>* b) {
      const float scale = (*b)[0].mean();
      if (scale > 0)
        for (Vec3f& c : *b) c /= scale;
    };
    normalize(&beta);
    for (std::array<Vec3f, K>& b : part_beta) normalize(&b);
  };
  auto model_of = [&] {
    std::array<Vec3f, LightingModel::kNumBasis> c;
    std::copy(beta.begin(), beta.begin() + LightingModel::kNumBasis, c.begin());
    return LightingModel(c, beta[K - 1], l);
  };
  auto update_irradiance = [&] {
    const LightingModel model = model_of();
    for (size_t i = 0; i < n; ++i) {
      const std::array<Vec3f, K>& b = beta_of(i);
      Vec3f e = Vec3f::Zero();
      for (int j = 0; j < K; ++j) e += basis[i][j] * b[j];
      irradiance[i] = model.valid() ? e.cwiseMax(Vec3f::Constant(0.05f * beta[0].minCoeff())) : e;
    }
  };
  // Relative residuals: their median over samples, and the weights of the next least-squares
  // solves: Huber's on the relative residual, over the model's square, so that every sample
  // counts by its relative error (dark cloth as much as bright skin).
  auto residuals = [&](bool reweight) {
    std::vector<float> errors(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3f m = gain[samples[i]->camera].cwiseProduct(albedo[samples[i]->vertex]).cwiseProduct(irradiance[i]);
      const float scale = std::max(m.mean(), 1e-4f);
      const float e = (samples[i]->rgb - m).norm() / (std::sqrt(3.0f) * scale);
      errors[i] = e;
      if (reweight) {
        const float h = e <= options.huber ? 1.0f : static_cast<float>(options.huber / e);
        weight[i] = h / (scale * scale);
      }
    }
    std::nth_element(errors.begin(), errors.begin() + n / 2, errors.end());
    return static_cast<double>(errors[n / 2]);
  };

  // Flat lighting first: albedo and gain alone.
  for (int it = 0; it < 3; ++it) {
    update_albedo();
    update_gain();
  }
  update_albedo();
  fit.median_flat = residuals(true);
  for (int it = 0; it < options.iterations; ++it) {
    residuals(true);
    update_beta();
    update_irradiance();
    update_albedo();
    update_gain();
    update_albedo();
  }
  fit.median_fitted = residuals(false);
  fit.model = model_of();
  fit.model.set_camera_gains(gain);
  if (num_parts > 0 && fit.model.valid()) {
    std::vector<std::array<Vec3f, LightingModel::kNumBasis>> coefficients(num_parts);
    std::vector<Vec3f> shadow(num_parts);
    for (int p = 0; p < num_parts; ++p) {
      std::copy(part_beta[p].begin(), part_beta[p].begin() + LightingModel::kNumBasis, coefficients[p].begin());
      shadow[p] = part_beta[p][K - 1];
    }
    try {
      fit.model.set_part_lighting(std::move(coefficients), std::move(shadow));
    } catch (const InputError&) {
      // A part's fit went astray (non-positive mean): the whole body's lighting for every part.
    }
  }
  return fit;
}

}  // namespace vbc
