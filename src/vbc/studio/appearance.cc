#include "vbc/studio/appearance.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vbc/studio/shadow_map.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

namespace {

constexpr int kNumLights = 3;  // key, fill, rim
constexpr int kLinearToSrgbSize = 4096;
constexpr int kSpecularSize = 1024;
constexpr int kNoiseBits = 12;  // 4096 quantile bins per channel, 36 of the 64 hash bits

uint64_t SplitMix64(uint64_t x) {
  uint64_t z = x + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) from a hash.
double Uniform(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

float SmoothStep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Table lookup with linear interpolation of f on [0, 1] sampled at size + 1 points.
inline float LerpTable(const float* table, int size, float x) {
  const float t = std::clamp(x, 0.0f, 1.0f) * size;
  const int i = std::min(static_cast<int>(t), size - 1);
  return table[i] + (t - i) * (table[i + 1] - table[i]);
}

double SrgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}
double LinearToSrgb(double c) {
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

// Standard normal quantile by bisection on erf (table construction only).
double NormalQuantile(double p) {
  double lo = -8, hi = 8;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void CheckColor(const char* field, const Vec3f& c) {
  if (!(c.minCoeff() >= 0 && c.maxCoeff() <= 1))
    VBC_THROW_INPUT("studio {} = ({}, {}, {}) must be in [0, 1] per channel", field, c.x(), c.y(), c.z());
}
void CheckRange(const char* field, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi))
    VBC_THROW_INPUT("studio {} = {} must be in [{}, {}]", field, value, lo, hi);
}
void CheckLight(const char* name, const StudioLight& light) {
  if (!light.direction_to_light.allFinite() || light.direction_to_light.norm() < 1e-6)
    VBC_THROW_INPUT("studio {}.direction_to_light must be a finite nonzero vector", name);
  CheckColor((std::string(name) + ".color").c_str(), light.color);
  if (!(light.intensity >= 0 && std::isfinite(light.intensity)))
    VBC_THROW_INPUT("studio {}.intensity = {} must be >= 0", name, light.intensity);
}

// Bilinear texture lookup in display bytes (BGR), returned as RGB in [0, 255].
inline Vec3f SampleTexture(const cv::Mat& texture, const Vec2f& uv) {
  const float x = uv.x() * texture.cols - 0.5f;
  const float y = uv.y() * texture.rows - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  const int x0 = std::clamp(static_cast<int>(fx), 0, texture.cols - 1);
  const int y0 = std::clamp(static_cast<int>(fy), 0, texture.rows - 1);
  const int x1 = std::min(std::max(static_cast<int>(fx) + 1, 0), texture.cols - 1);
  const int y1 = std::min(std::max(static_cast<int>(fy) + 1, 0), texture.rows - 1);
  const uint8_t* r0 = texture.ptr<uint8_t>(y0);
  const uint8_t* r1 = texture.ptr<uint8_t>(y1);
  Vec3f out;
  for (int c = 0; c < 3; ++c) {
    const float top = r0[3 * x0 + c] + ax * (r0[3 * x1 + c] - r0[3 * x0 + c]);
    const float bottom = r1[3 * x0 + c] + ax * (r1[3 * x1 + c] - r1[3 * x0 + c]);
    out[2 - c] = top + ay * (bottom - top);
  }
  return out;
}

}  // namespace

// ---- options -----------------------------------------------------------------------------------

void StudioOptions::Check() const {
  if (supersample < 1 || supersample > 4)
    VBC_THROW_INPUT("studio supersample = {} must be in 1..4", supersample);
  CheckLight("key", key);
  CheckLight("fill", fill);
  CheckLight("rim", rim);
  CheckColor("ambient_color", ambient_color);
  CheckRange("ambient_intensity", ambient_intensity, 0, 10);
  if (!(exposure > 0 && std::isfinite(exposure)))
    VBC_THROW_INPUT("studio exposure = {} must be > 0", exposure);
  CheckRange("specular_strength", specular_strength, 0, 1);
  CheckRange("specular_exponent", specular_exponent, 1, 512);
  CheckRange("shadow_map_size", shadow_map_size, 64, 4096);
  CheckRange("shadow_bias_m", shadow_bias_m, 0, 1);
  CheckRange("shadow_normal_offset_texels", shadow_normal_offset_texels, 0, 16);
  CheckRange("shadow_pcf_radius", shadow_pcf_radius, 0, 3);
  CheckRange("shadow_strength", shadow_strength, 0, 1);
  CheckRange("floor_shadow", floor_shadow, 0, 1);
  CheckRange("fold_strength", fold_strength, 0, 4);
  if (!(fold_period_m > 0.005f && fold_period_m < 0.5f))
    VBC_THROW_INPUT("studio fold_period_m = {} must be in (0.005, 0.5)", fold_period_m);
  if (!(fold_window > 0 && fold_window <= 1))
    VBC_THROW_INPUT("studio fold_window = {} must be in (0, 1]", fold_window);
  if (!(fold_min_bend_deg >= 0 && fold_min_bend_deg < fold_full_bend_deg && fold_full_bend_deg <= 180))
    VBC_THROW_INPUT("studio fold bends: need 0 <= fold_min_bend_deg ({}) < fold_full_bend_deg ({}) <= 180",
                    fold_min_bend_deg, fold_full_bend_deg);
  CheckRange("fold_outside", fold_outside, 0, 1);
  CheckRange("fold_normal_tilt", fold_normal_tilt, 0, 2);
  CheckRange("fold_darkening", fold_darkening, 0, 1);
  CheckRange("crease_darkening", crease_darkening, 0, 1);
  if (!(crease_min_bend_deg >= 0 && crease_min_bend_deg < crease_full_bend_deg && crease_full_bend_deg <= 180))
    VBC_THROW_INPUT("studio crease bends: need 0 <= crease_min_bend_deg ({}) < crease_full_bend_deg ({}) <= 180",
                    crease_min_bend_deg, crease_full_bend_deg);
  CheckRange("noise_sigma", noise_sigma, 0, 32);
  CheckRange("response_gain_spread", response_gain_spread, 0, 0.5);
  CheckRange("response_offset_spread", response_offset_spread, 0, 0.5);
  CheckColor("backdrop_bottom", backdrop_bottom);
  CheckColor("backdrop_top", backdrop_top);
  CheckColor("floor_color", floor_color);
  if (!(cyclorama_radius_m > 0 && std::isfinite(cyclorama_radius_m)))
    VBC_THROW_INPUT("studio cyclorama_radius_m = {} must be > 0", cyclorama_radius_m);
  if (!(cyclorama_height_m > 0 && std::isfinite(cyclorama_height_m)))
    VBC_THROW_INPUT("studio cyclorama_height_m = {} must be > 0", cyclorama_height_m);
}

CameraResponse MakeCameraResponse(const StudioOptions& options, int camera_index) {
  VBC_CHECK_GE(camera_index, 0);
  const uint64_t base = SplitMix64(options.seed ^ SplitMix64(0x5eed0000ull + camera_index));
  CameraResponse response;
  for (int c = 0; c < 3; ++c) {
    const double g = 2 * Uniform(SplitMix64(base + c)) - 1;
    const double o = 2 * Uniform(SplitMix64(base + 3 + c)) - 1;
    response.gain[c] = static_cast<float>(1 + options.response_gain_spread * g);
    response.offset[c] = static_cast<float>(options.response_offset_spread * o);
  }
  return response;
}

// ---- renderer ----------------------------------------------------------------------------------

struct StudioRenderer::Scratch {
  std::vector<Vec3f> positions, normals;
  std::vector<float> amplitude, crease;
  std::vector<Vec3f> axis;
  RasterBuffers view, light;
  std::array<ShadowMap, kNumLights> shadows;
};

StudioRenderer::StudioRenderer(const StudioOptions& options, const Actor& actor)
    : options_((options.Check(), options)), actor_(actor), folds_(options, actor) {
  const Mesh& mesh = actor.mesh;
  mesh.Validate();
  if (mesh.uvs.size() != mesh.positions.size())
    throw InputError(actor.name, "mesh", "the studio needs one UV per vertex");
  for (const Material& material : mesh.materials) {
    cv::Mat texture;
    if (material.texture.empty()) {
    } else if (material.texture.type() == CV_8UC3) {
      texture = material.texture;
    } else if (material.texture.type() == CV_8UC4) {
      cv::cvtColor(material.texture, texture, cv::COLOR_BGRA2BGR);
    } else if (material.texture.type() == CV_8UC1) {
      cv::cvtColor(material.texture, texture, cv::COLOR_GRAY2BGR);
    } else {
      throw InputError(actor.name, "material '" + material.name + "'",
                       "texture must be 8-bit with 1, 3 or 4 channels");
    }
    std::vector<cv::Mat> levels;
    if (!texture.empty()) {
      levels.push_back(texture);
      while (levels.back().cols > 1 && levels.back().rows > 1) {
        cv::Mat half;
        cv::resize(levels.back(), half, cv::Size(levels.back().cols / 2, levels.back().rows / 2), 0, 0, cv::INTER_AREA);
        levels.push_back(half);
      }
    }
    mips_.push_back(std::move(levels));
  }
  face_texels_per_m_.assign(mesh.num_faces(), 0.f);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int m = mesh.face_materials.empty() ? 0 : mesh.face_materials[f];
    if (m >= static_cast<int>(mips_.size()) || mips_[m].empty()) continue;
    const Vec3i& t = mesh.faces[f];
    const Vec2f du = mesh.uvs[t[1]] - mesh.uvs[t[0]], dv = mesh.uvs[t[2]] - mesh.uvs[t[0]];
    const double uv_area = 0.5 * std::abs(du.x() * dv.y() - du.y() * dv.x()) * mips_[m][0].cols * mips_[m][0].rows;
    const double area = 0.5 * (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]).norm();
    if (area > 1e-12) face_texels_per_m_[f] = static_cast<float>(std::sqrt(uv_area / area));
  }

  face_is_head_.assign(mesh.num_faces(), 0);
  for (int f : actor.head_faces) {
    if (f < 0 || f >= mesh.num_faces())
      throw InputError(actor.name, "head_faces", fmt::format("face {} of {}", f, mesh.num_faces()));
    face_is_head_[f] = 1;
  }

  srgb_to_linear_.resize(257);
  for (int i = 0; i <= 256; ++i) srgb_to_linear_[i] = static_cast<float>(SrgbToLinear(std::min(i, 255) / 255.0));
  linear_to_srgb_.resize(kLinearToSrgbSize + 1);
  for (int i = 0; i <= kLinearToSrgbSize; ++i)
    linear_to_srgb_[i] = static_cast<float>(LinearToSrgb(static_cast<double>(i) / kLinearToSrgbSize));
  specular_power_.resize(kSpecularSize + 1);
  for (int i = 0; i <= kSpecularSize; ++i)
    specular_power_[i] = static_cast<float>(std::pow(static_cast<double>(i) / kSpecularSize, options_.specular_exponent));
  normal_quantiles_.resize(1 << kNoiseBits);
  for (int i = 0; i < (1 << kNoiseBits); ++i)
    normal_quantiles_[i] = static_cast<float>(NormalQuantile((i + 0.5) / (1 << kNoiseBits)));
}

StudioRenderer::~StudioRenderer() = default;

std::unique_ptr<StudioRenderer::Scratch> StudioRenderer::AcquireScratch() const {
  std::lock_guard<std::mutex> lock(scratch_mutex_);
  if (scratch_pool_.empty()) return std::make_unique<Scratch>();
  std::unique_ptr<Scratch> scratch = std::move(scratch_pool_.back());
  scratch_pool_.pop_back();
  return scratch;
}

void StudioRenderer::ReleaseScratch(std::unique_ptr<Scratch> scratch) const {
  std::lock_guard<std::mutex> lock(scratch_mutex_);
  scratch_pool_.push_back(std::move(scratch));
}

void StudioRenderer::FoldAmplitudes(const Pose& pose, std::vector<float>* amplitude,
                                    std::vector<float>* crease) const {
  std::vector<Vec3f> axis;
  folds_.Compute(pose, SkinningTransforms(actor_.skeleton, pose), amplitude, crease, &axis);
}

StudioView StudioRenderer::Render(const Pose& pose, const Camera& camera,
                                  const CameraResponse& response, uint64_t noise_key) const {
  const StudioOptions& o = options_;
  const Mesh& mesh = actor_.mesh;
  if (pose.rotations.size() != static_cast<size_t>(actor_.skeleton.num_joints()))
    throw InputError(actor_.name, "pose", fmt::format("has {} joint rotations, the skeleton {}",
                                                      pose.rotations.size(), actor_.skeleton.num_joints()));
  camera.Check("studio camera");
  std::unique_ptr<Scratch> scratch = AcquireScratch();
  Scratch& s = *scratch;

  // Pose the mesh and the folds.
  const std::vector<Affine3f> skinning = SkinningTransforms(actor_.skeleton, pose);
  SkinMesh(mesh.positions, mesh.normals, actor_.weights, skinning, &s.positions, &s.normals);
  folds_.Compute(pose, skinning, &s.amplitude, &s.crease, &s.axis);

  // Lights in the world; a shadow map per shadowing light around the posed actor's bounding sphere.
  const StudioLight* lights[kNumLights] = {&o.key, &o.fill, &o.rim};
  Vec3f light_dir[kNumLights], light_rgb[kNumLights];
  bool light_on[kNumLights], light_shadow[kNumLights];
  AlignedBox3 box;
  for (const Vec3f& p : s.positions) box.Extend(p.cast<double>());
  const Vec3f sphere_center = box.Center().cast<float>();
  float sphere_radius = 0;
  for (const Vec3f& p : s.positions) sphere_radius = std::max(sphere_radius, (p - sphere_center).squaredNorm());
  sphere_radius = std::sqrt(sphere_radius);
  int floor_shadow_light = -1;
  for (int l = 0; l < kNumLights; ++l) {
    light_dir[l] = lights[l]->direction_to_light.normalized();
    light_rgb[l] = lights[l]->color * lights[l]->intensity;
    light_on[l] = lights[l]->intensity > 0;
    light_shadow[l] = light_on[l] && lights[l]->casts_shadow && o.shadow_strength > 0 && !o.hide_actor;
    if (light_shadow[l]) {
      s.shadows[l].Build(light_dir[l], s.positions, mesh.faces, sphere_center, sphere_radius,
                         o.shadow_map_size, &s.light);
      if (floor_shadow_light < 0 && light_dir[l].y() > 0.05f) floor_shadow_light = l;
    }
  }
  const Vec3f ambient = o.ambient_color * o.ambient_intensity;

  // Rasterize with s x s samples per pixel (coverage); shading uses the front-most sample.
  RasterOptions raster;
  raster.supersample = o.supersample;
  raster.compute_barycentrics = true;
  raster.compute_labels = false;
  raster.compute_coverage = true;
  raster.parallel = true;
  static const std::vector<Vec3i> kNoFaces;
  Rasterize(raster, camera, s.positions, o.hide_actor ? kNoFaces : mesh.faces, {}, &s.view);

  const int width = camera.width, height = camera.height;
  StudioView view;
  view.image.create(height, width, CV_8UC3);
  view.mask.create(height, width, CV_8UC1);
  view.coverage.create(height, width, CV_8UC1);
  view.head_mask.create(height, width, CV_8UC1);

  // Camera rays in the world, linear in the pixel: ray(x, y) = ray0 + x ray_dx + y ray_dy.
  const Mat3f world_from_cam = camera.cam_from_world.linear().transpose().cast<float>();
  const Vec3f eye = camera.CenterInWorld().cast<float>();
  const Vec3f ray0 = world_from_cam * Vec3f(static_cast<float>(-camera.cx / camera.fx),
                                            static_cast<float>(-camera.cy / camera.fy), 1.0f);
  const Vec3f ray_dx = world_from_cam.col(0) / static_cast<float>(camera.fx);
  const Vec3f ray_dy = world_from_cam.col(1) / static_cast<float>(camera.fy);
  const float cyc_r2 = o.cyclorama_radius_m * o.cyclorama_radius_m;
  const float eye_c = eye.x() * eye.x() + eye.z() * eye.z() - cyc_r2;  // < 0 inside the cyclorama

  const uint64_t noise_base = SplitMix64(o.seed ^ SplitMix64(noise_key ^ 0x6e6f697365ull));
  const float noise_scale = o.noise_sigma / 255.0f;
  const float two_pi = 2 * static_cast<float>(M_PI);
  const float inv_focal = static_cast<float>(2 / (camera.fx + camera.fy));
  const RasterBuffers& rb = s.view;

  // Backdrop colour (display RGB) seen along the ray through pixel (x, y).
  auto backdrop = [&](int x, int y) -> Vec3f {
    const Vec3f d = ray0 + static_cast<float>(x) * ray_dx + static_cast<float>(y) * ray_dy;
    if (d.y() < 0 && eye.y() > 0) {
      const float t = -eye.y() / d.y();
      const Vec3f p = eye + t * d;
      const float rho2 = p.x() * p.x() + p.z() * p.z();
      if (rho2 < cyc_r2) {
        // Floor, fading into the wall's foot (the cove of the cyclorama); the key light's shadow.
        const float fade = SmoothStep(0.45f, 1.0f, std::sqrt(rho2 / cyc_r2));
        Vec3f c = o.floor_color + fade * (o.backdrop_bottom - o.floor_color);
        if (floor_shadow_light >= 0 && o.floor_shadow > 0) {
          const float vis = s.shadows[floor_shadow_light].Visibility(
              p, Vec3f::UnitY(), o.shadow_bias_m, 0, o.shadow_pcf_radius);
          c *= 1 - o.floor_shadow * o.shadow_strength * (1 - vis);
        }
        return c;
      }
    }
    // Wall: where the ray leaves the cylinder, gradient with height.
    float h;
    const float a = d.x() * d.x() + d.z() * d.z();
    if (eye_c < 0 && a > 1e-12f) {
      const float b = eye.x() * d.x() + eye.z() * d.z();
      const float t = (-b + std::sqrt(std::max(0.f, b * b - a * eye_c))) / a;
      h = eye.y() + t * d.y();
    } else {
      h = d.y() > 0 ? o.cyclorama_height_m : 0;  // outside the cyclorama or looking straight up
    }
    const float k = std::clamp(h / o.cyclorama_height_m, 0.f, 1.f);
    return o.backdrop_bottom + k * (o.backdrop_top - o.backdrop_bottom);
  };

  // The lit actor (display RGB) at the front-most sample of pixel i.
  auto shade = [&](int i) -> Vec3f {
    const int f = rb.face_id[i];
    const Vec3i& tri = mesh.faces[f];
    const float b1 = rb.barycentrics[i].x(), b2 = rb.barycentrics[i].y(), b0 = 1 - b1 - b2;
    const Vec3f p = b0 * s.positions[tri[0]] + b1 * s.positions[tri[1]] + b2 * s.positions[tri[2]];
    Vec3f n = (b0 * s.normals[tri[0]] + b1 * s.normals[tri[1]] + b2 * s.normals[tri[2]]).normalized();
    const Vec3f to_eye = (eye - p).normalized();
    if (n.dot(to_eye) < 0) n = -n;  // back faces seen through holes

    // Cloth folds: stripes across the limb tilt the normal along the posed bone axis and darken
    // the troughs; the crease darkens the inside of bent joints.
    float occlusion = 1;
    float amp_c[3], crease_c[3], phase_c[3];
    Vec3f axis_c[3];
    const int mixed = folds_.face_mixed()[f];
    for (int k = 0; k < 3; ++k) {
      const bool same = mixed < 0 || folds_.mixed_faces()[mixed].same_site[k];
      amp_c[k] = same ? s.amplitude[tri[k]] : 0.f;
      crease_c[k] = same ? s.crease[tri[k]] : 0.f;
      axis_c[k] = same ? s.axis[tri[k]] : Vec3f::Zero();
      phase_c[k] = mixed < 0 ? folds_.phase()[tri[k]] : folds_.mixed_faces()[mixed].phase[k];
    }
    const float amp = b0 * amp_c[0] + b1 * amp_c[1] + b2 * amp_c[2];
    if (amp > 1e-3f) {
      const float phase = two_pi * (b0 * phase_c[0] + b1 * phase_c[1] + b2 * phase_c[2]);
      const float c = std::cos(phase), sn = std::sin(phase);
      const Vec3f axis = b0 * axis_c[0] + b1 * axis_c[1] + b2 * axis_c[2];
      const Vec3f tangent = axis - axis.dot(n) * n;
      n = (n - (o.fold_normal_tilt * amp * c) * tangent).normalized();
      occlusion *= 1 - o.fold_darkening * std::min(amp, 1.f) * (0.5f - 0.5f * sn);
    }
    const float crease = b0 * crease_c[0] + b1 * crease_c[1] + b2 * crease_c[2];
    occlusion *= 1 - crease;

    // Albedo (linear RGB).
    const int m = mesh.face_materials.empty() ? 0 : mesh.face_materials[f];
    Vec3f albedo;
    if (m < static_cast<int>(mips_.size()) && !mips_[m].empty()) {
      const Vec2f uv = b0 * mesh.uvs[tri[0]] + b1 * mesh.uvs[tri[1]] + b2 * mesh.uvs[tri[2]];
      // Trilinear: texels per pixel from the face's density, the depth and the foreshortening
      // (geometric mean of the two footprint axes).
      const std::vector<cv::Mat>& levels = mips_[m];
      const float texels = face_texels_per_m_[f] * rb.depth[i] * inv_focal /
                           std::sqrt(std::max(0.1f, n.dot(to_eye)));
      const float lod = std::clamp(texels > 1 ? std::log2(texels) : 0.f, 0.f,
                                   static_cast<float>(levels.size() - 1));
      const int l0 = static_cast<int>(lod);
      const float t = lod - l0;
      Vec3f srgb = SampleTexture(levels[l0], uv);
      if (t > 0.01f && l0 + 1 < static_cast<int>(levels.size()))
        srgb += t * (SampleTexture(levels[l0 + 1], uv) - srgb);
      for (int c = 0; c < 3; ++c) albedo[c] = LerpTable(srgb_to_linear_.data(), 256, srgb[c] / 256.f);
    } else {
      albedo = m < static_cast<int>(mesh.materials.size()) ? mesh.materials[m].base_color : Vec3f(0.8f, 0.8f, 0.8f);
    }

    // Ambient + Lambert + Blinn-Phong per light, shadowed.
    Vec3f diffuse = occlusion * ambient;
    Vec3f specular = Vec3f::Zero();
    for (int l = 0; l < kNumLights; ++l) {
      if (!light_on[l]) continue;
      const float ndl = n.dot(light_dir[l]);
      if (ndl <= 0) continue;
      float visible = 1;
      if (light_shadow[l]) {
        visible = 1 - o.shadow_strength *
                          (1 - s.shadows[l].Visibility(p, n, o.shadow_bias_m,
                                                       o.shadow_normal_offset_texels, o.shadow_pcf_radius));
      }
      diffuse += (ndl * visible * occlusion) * light_rgb[l];
      const Vec3f half = (light_dir[l] + to_eye).normalized();
      const float ndh = std::max(0.f, n.dot(half));
      specular += (o.specular_strength * visible * LerpTable(specular_power_.data(), kSpecularSize, ndh)) * light_rgb[l];
    }
    const Vec3f linear = o.exposure * (albedo.cwiseProduct(diffuse) + specular);
    Vec3f display;
    for (int c = 0; c < 3; ++c) display[c] = LerpTable(linear_to_srgb_.data(), kLinearToSrgbSize, linear[c]);
    return display;
  };

  // Composite, camera response, sensor noise, quantization; parallel over row bands.
  ParallelForRange(height, 8, [&](int64_t row_begin, int64_t row_end) {
    for (int y = static_cast<int>(row_begin); y < row_end; ++y) {
      uint8_t* out = view.image.ptr<uint8_t>(y);
      uint8_t* mask = view.mask.ptr<uint8_t>(y);
      uint8_t* alpha = view.coverage.ptr<uint8_t>(y);
      uint8_t* head = view.head_mask.ptr<uint8_t>(y);
      for (int x = 0; x < width; ++x) {
        const int i = y * width + x;
        const int coverage = rb.coverage[i];
        Vec3f color;
        if (rb.face_id[i] >= 0 && coverage > 0) {
          color = shade(i);
          if (coverage < 255) {
            const float a = coverage / 255.f;
            color = a * color + (1 - a) * backdrop(x, y);
          }
        } else {
          color = backdrop(x, y);
        }
        color = response.gain.cwiseProduct(color) + response.offset;
        const uint64_t h = SplitMix64(noise_base + static_cast<uint64_t>(i));
        for (int c = 0; c < 3; ++c) {
          const float noise = normal_quantiles_[(h >> (kNoiseBits * c)) & ((1 << kNoiseBits) - 1)];
          const float v = 255.f * (color[c] + noise_scale * noise);
          out[3 * x + 2 - c] = static_cast<uint8_t>(std::clamp(v + 0.5f, 0.f, 255.f));
        }
        alpha[x] = static_cast<uint8_t>(coverage);
        mask[x] = 2 * coverage >= 255 ? 255 : 0;
        head[x] = mask[x] && rb.face_id[i] >= 0 && face_is_head_[rb.face_id[i]] ? 255 : 0;
      }
    }
  });

  ReleaseScratch(std::move(scratch));
  return view;
}

}  // namespace vbc
