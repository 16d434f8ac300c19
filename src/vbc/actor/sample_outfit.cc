#include "vbc/actor/sample_outfit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "vbc/actor/uv_atlas.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// ---------------------------------------------------------------------------------------------
// Seeded value noise in [0, 1): an integer hash on the lattice, smoothly interpolated.

uint32_t HashLattice(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  uint32_t h = seed * 0x9E3779B1u + 0x7F4A7C15u;
  h ^= static_cast<uint32_t>(x) * 0x8DA6B343u;
  h ^= static_cast<uint32_t>(y) * 0xD8163841u;
  h ^= static_cast<uint32_t>(z) * 0xCB1AB31Fu;
  h ^= h >> 16;  // murmur3 finalizer
  h *= 0x85EBCA6Bu;
  h ^= h >> 13;
  h *= 0xC2B2AE35u;
  h ^= h >> 16;
  return h;
}

float LatticeValue(int32_t x, int32_t y, int32_t z, uint32_t seed) {
  return static_cast<float>(HashLattice(x, y, z, seed) >> 8) * (1.0f / 16777216.0f);
}

// Value noise of a point given in lattice units (one cell = one unit).
float ValueNoise(const Vec3f& p, uint32_t seed) {
  const Vec3f cell = p.array().floor();
  const Vec3f f = p - cell;
  const Vec3f s = f.array() * f.array() * (3.0f - 2.0f * f.array());
  const int x = static_cast<int>(cell.x()), y = static_cast<int>(cell.y()),
            z = static_cast<int>(cell.z());
  float corner[2][2][2];
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx)
        corner[dz][dy][dx] = LatticeValue(x + dx, y + dy, z + dz, seed);
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  float plane[2];
  for (int dz = 0; dz < 2; ++dz) {
    plane[dz] = lerp(lerp(corner[dz][0][0], corner[dz][0][1], s.x()),
                     lerp(corner[dz][1][0], corner[dz][1][1], s.x()), s.y());
  }
  return lerp(plane[0], plane[1], s.z());
}

float ValueNoise2(float x, float y, uint32_t seed) { return ValueNoise(Vec3f(x, y, 0.5f), seed); }

// Noise with cells of `cell_m` metres; `channel` decorrelates patterns that share a seed.
float NoiseAt(const Vec3f& p_m, float cell_m, uint32_t seed, uint32_t channel) {
  return ValueNoise(p_m / cell_m, seed ^ (channel * 0x68E31DA4u));
}

// ---------------------------------------------------------------------------------------------
// Small colour and shape helpers. Colours are BGR floats in [0, 255].

Vec3f ToVec(const cv::Vec3b& c) { return Vec3f(c[0], c[1], c[2]); }
Vec3f Mix(const Vec3f& a, const Vec3f& b, float t) { return a + (b - a) * t; }
float Frac(float x) { return x - std::floor(x); }
float Clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }
// Dashed stitching: on for `duty` of every `period` metres along `along`.
bool Dash(float along, float period = 0.004f, float duty = 0.62f) {
  return Frac(along / period) < duty;
}

// Distance from a 2D point to a polyline (closed: last point joins the first).
float DistanceToPolyline(const Vec2f& q, const std::vector<Vec2f>& points, bool closed) {
  float best = 1e9f;
  const size_t n = points.size();
  const size_t segments = closed ? n : n - 1;
  for (size_t i = 0; i < segments; ++i) {
    const Vec2f& a = points[i];
    const Vec2f& b = points[(i + 1) % n];
    const Vec2f ab = b - a;
    const float t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12f), 0.0f, 1.0f);
    best = std::min(best, (q - (a + t * ab)).norm());
  }
  return best;
}

bool InsidePolygon(const Vec2f& q, const std::vector<Vec2f>& points) {
  bool inside = false;
  for (size_t i = 0, j = points.size() - 1; i < points.size(); j = i++) {
    const Vec2f& a = points[i];
    const Vec2f& b = points[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) &&
        q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      inside = !inside;
    }
  }
  return inside;
}

// ---------------------------------------------------------------------------------------------
// Body frame: bone segments from the joints and the outfit's boundaries.

enum class Limb { kTorso, kNeck, kHead, kUpperArm, kForearm, kHand, kThigh, kShin, kFoot };

struct Bone {
  Limb limb;
  int side;  // +1 left (+X), -1 right, 0 centre
  Vec3f a, b;
  float radius;  // nominal limb radius, metres: distances are compared in units of it
};

struct BoneHit {
  const Bone* bone = nullptr;
  float t = 0;  // along a -> b in [0, 1]
  Vec3f closest = Vec3f::Zero();
};

// Face features of the sample body, metres from the Head joint (x from its mid-plane, y above
// it), measured on the MakeHuman base mesh: eyeballs at x = +-0.03, y = 1.554; nose tip at
// y = 1.52; lips meet at y = 1.488.
struct FaceLayout {
  float eye_dx = 0.031f, eye_dy = 0.054f;  // eye centres from the Head joint
  float eye_half_w = 0.0125f, eye_half_h = 0.0052f;
  float iris_r = 0.0050f, pupil_r = 0.0022f;
  float brow_dy = 0.072f, brow_x0 = 0.012f, brow_x1 = 0.056f, brow_half_h = 0.0028f;
  float nostril_dx = 0.0085f, nostril_dy = 0.0135f;  // nostrils: 4 x 2.8 mm
  float mouth_dy = -0.012f, mouth_half_w = 0.024f, lip_half_h = 0.0092f;
  float front_dz = 0.06f;  // features only in front of Head.z + front_dz
};

struct BodyFrame {
  std::vector<Bone> bones;
  Vec3f hips, spine1, neck, neck1, head;
  std::array<Vec3f, 2> up_leg, knee, ankle, toe;  // [0] left, [1] right
  float hem_y = 0, belt_top = 0, belt_bottom = 0, shoe_top = 0;
};

Vec3f JointOrThrow(const std::map<std::string, Vec3d>& joints, const std::string& name,
                   std::vector<std::string>* missing) {
  auto it = joints.find(name);
  if (it == joints.end()) {
    missing->push_back(name);
    return Vec3f::Zero();
  }
  return it->second.cast<float>();
}

BodyFrame MakeBodyFrame(const OutfitOptions& options, const std::map<std::string, Vec3d>& joints) {
  std::vector<std::string> missing;
  auto J = [&](const std::string& name) { return JointOrThrow(joints, name, &missing); };
  BodyFrame frame;
  frame.hips = J("Hips");
  const Vec3f lower_back = J("LowerBack"), spine = J("Spine");
  frame.spine1 = J("Spine1");
  frame.neck = J("Neck");
  frame.neck1 = J("Neck1");
  frame.head = J("Head");
  auto& bones = frame.bones;
  bones.push_back({Limb::kTorso, 0, frame.hips, lower_back, 0.13f});
  bones.push_back({Limb::kTorso, 0, lower_back, spine, 0.13f});
  bones.push_back({Limb::kTorso, 0, spine, frame.spine1, 0.13f});
  bones.push_back({Limb::kTorso, 0, frame.spine1, frame.neck, 0.12f});
  bones.push_back({Limb::kNeck, 0, frame.neck, frame.neck1, 0.055f});
  bones.push_back({Limb::kNeck, 0, frame.neck1, frame.head, 0.055f});
  const Vec3f head_dir = (frame.head - frame.neck1).normalized();
  bones.push_back({Limb::kHead, 0, frame.head, frame.head + 0.155f * head_dir, 0.085f});
  for (int s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "Left" : "Right";
    const int sign = s == 0 ? 1 : -1;
    const Vec3f shoulder = J(side + "Shoulder"), arm = J(side + "Arm");
    const Vec3f fore_arm = J(side + "ForeArm"), hand = J(side + "Hand");
    frame.up_leg[s] = J(side + "UpLeg");
    frame.knee[s] = J(side + "Leg");
    frame.ankle[s] = J(side + "Foot");
    frame.toe[s] = J(side + "ToeBase");
    const Vec3f hand_dir = (hand - fore_arm).normalized();
    const Vec3f toe_dir = (frame.toe[s] - frame.ankle[s]).normalized();
    bones.push_back({Limb::kTorso, sign, shoulder, arm, 0.07f});
    bones.push_back({Limb::kTorso, sign, frame.hips, frame.up_leg[s], 0.11f});
    bones.push_back({Limb::kUpperArm, sign, arm, fore_arm, 0.045f});
    bones.push_back({Limb::kForearm, sign, fore_arm, hand, 0.038f});
    bones.push_back({Limb::kHand, sign, hand, hand + 0.16f * hand_dir, 0.03f});
    bones.push_back({Limb::kThigh, sign, frame.up_leg[s], frame.knee[s], 0.075f});
    bones.push_back({Limb::kShin, sign, frame.knee[s], frame.ankle[s], 0.05f});
    bones.push_back({Limb::kFoot, sign, frame.ankle[s], frame.toe[s], 0.04f});
    bones.push_back({Limb::kFoot, sign, frame.toe[s], frame.toe[s] + 0.07f * toe_dir, 0.035f});
  }
  if (!missing.empty()) {
    throw InputError("", "joint_heads_in_world",
                     "missing cmu_mb joints needed by the sample outfit: " + JoinNames(missing));
  }
  frame.hem_y = frame.hips.y() + static_cast<float>(options.hem_above_hips_m);
  frame.belt_top = frame.hem_y - 0.002f;
  frame.belt_bottom = frame.hem_y - 0.030f;
  frame.shoe_top = 0.5f * (frame.ankle[0].y() + frame.ankle[1].y()) +
                   static_cast<float>(options.shoe_top_above_ankle_m);
  return frame;
}

BoneHit NearestBone(const BodyFrame& frame, const Vec3f& p) {
  BoneHit best;
  float best_score = 1e30f;
  for (const Bone& bone : frame.bones) {
    const Vec3f ab = bone.b - bone.a;
    const float t = std::clamp((p - bone.a).dot(ab) / ab.squaredNorm(), 0.0f, 1.0f);
    const Vec3f closest = bone.a + t * ab;
    const float score = (p - closest).norm() / bone.radius;
    if (score < best_score) {
      best_score = score;
      best = {&bone, t, closest};
    }
  }
  return best;
}

// ---------------------------------------------------------------------------------------------
// Prints: an image with alpha placed on the body by the 3D (x, y) of a texel.

struct Print {
  cv::Mat3b color;
  cv::Mat1b alpha;
  float x_left = 0, y_top = 0, width_m = 0, height_m = 0;  // box in the world x-y plane
  bool seen_from_behind = false;  // true: the print's left edge is at +x (read from behind)

  // Returns alpha in [0, 1] and the colour at (x, y); bilinear.
  float Sample(float x, float y, Vec3f* color_out) const {
    if (color.empty()) return 0.0f;
    const float u = (seen_from_behind ? (x_left - x) : (x - x_left)) / width_m;
    const float v = (y_top - y) / height_m;
    if (u < 0 || u >= 1 || v < 0 || v >= 1) return 0.0f;
    const float px = u * color.cols - 0.5f, py = v * color.rows - 0.5f;
    const int x0 = std::clamp(static_cast<int>(std::floor(px)), 0, color.cols - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor(py)), 0, color.rows - 1);
    const int x1 = std::min(x0 + 1, color.cols - 1), y1 = std::min(y0 + 1, color.rows - 1);
    const float fx = Clamp01(px - x0), fy = Clamp01(py - y0);
    const float w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    const cv::Point pts[4] = {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}};
    float a = 0;
    Vec3f c = Vec3f::Zero();
    for (int k = 0; k < 4; ++k) {
      const float ak = w[k] * alpha(pts[k]) / 255.0f;
      a += ak;
      c += ak * ToVec(color(pts[k]));
    }
    if (a > 1e-6f) *color_out = c / a;
    return a;
  }
};

// Emblem (a ring around a five-pointed star) above `text`, on a transparent canvas.
Print MakeChestPrint(const OutfitOptions& options, const BodyFrame& frame) {
  const int width = 800, emblem_h = 300, text_h = 230;
  Print print;
  print.color = cv::Mat3b(emblem_h + text_h, width, cv::Vec3b(0, 0, 0));
  print.alpha = cv::Mat1b(print.color.size(), uint8_t{0});
  const cv::Scalar ring(options.print_color), letters(options.lettering_color);
  const cv::Point centre(width / 2, emblem_h / 2 + 10);
  const auto draw_both = [&](auto&& draw) {
    draw(static_cast<cv::Mat&>(print.color), true);
    draw(static_cast<cv::Mat&>(print.alpha), false);
  };
  draw_both([&](cv::Mat& m, bool colour) {
    cv::circle(m, centre, 125, colour ? ring : cv::Scalar(255), 26, cv::LINE_AA);
    std::vector<cv::Point> star;
    for (int k = 0; k < 10; ++k) {
      const double angle = -kPi / 2 + k * kPi / 5;
      const double r = k % 2 == 0 ? 92 : 37;
      star.emplace_back(centre.x + static_cast<int>(std::lround(r * std::cos(angle))),
                        centre.y + static_cast<int>(std::lround(r * std::sin(angle))));
    }
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{star}, colour ? letters : cv::Scalar(255),
                 cv::LINE_AA);
  });
  if (!options.chest_text.empty()) {
    const int font = cv::FONT_HERSHEY_DUPLEX, thickness = 22;
    int baseline = 0;
    const cv::Size unit = cv::getTextSize(options.chest_text, font, 1.0, thickness, &baseline);
    const double scale = std::min((width - 40.0) / unit.width, (text_h - 50.0) / unit.height);
    const cv::Size size = cv::getTextSize(options.chest_text, font, scale, thickness, &baseline);
    const cv::Point origin((width - size.width) / 2, emblem_h + (text_h + size.height) / 2 - 10);
    draw_both([&](cv::Mat& m, bool colour) {
      cv::putText(m, options.chest_text, origin, font, scale, colour ? letters : cv::Scalar(255),
                  thickness, cv::LINE_AA);
    });
  }
  print.width_m = static_cast<float>(options.chest_print_width_m);
  print.height_m = print.width_m * print.color.rows / print.color.cols;
  print.x_left = frame.spine1.x() - 0.5f * print.width_m;
  print.y_top = frame.neck.y() - 0.082f;
  return print;
}

// A large number on the back, read from behind.
Print MakeBackPrint(const OutfitOptions& options, const BodyFrame& frame) {
  Print print;
  if (options.back_text.empty()) return print;
  const int width = 600, height = 520, font = cv::FONT_HERSHEY_DUPLEX, thickness = 30;
  print.color = cv::Mat3b(height, width, cv::Vec3b(0, 0, 0));
  print.alpha = cv::Mat1b(height, width, uint8_t{0});
  int baseline = 0;
  const cv::Size unit = cv::getTextSize(options.back_text, font, 1.0, thickness, &baseline);
  const double scale = std::min((width - 40.0) / unit.width, (height - 60.0) / unit.height);
  const cv::Size size = cv::getTextSize(options.back_text, font, scale, thickness, &baseline);
  const cv::Point origin((width - size.width) / 2, (height + size.height) / 2);
  cv::putText(print.color, options.back_text, origin, font, scale, cv::Scalar(options.print_color),
              thickness, cv::LINE_AA);
  cv::putText(print.alpha, options.back_text, origin, font, scale, cv::Scalar(255), thickness,
              cv::LINE_AA);
  print.width_m = 0.17f;
  print.height_m = print.width_m * height / width;
  print.x_left = frame.spine1.x() + 0.5f * print.width_m;
  print.y_top = frame.neck.y() - 0.075f;
  print.seen_from_behind = true;
  return print;
}

// ---------------------------------------------------------------------------------------------
// The painter: material and colour of one rest-pose surface point.

class OutfitPainter {
 public:
  OutfitPainter(const OutfitOptions& options, const BodyFrame& frame)
      : o_(options),
        f_(frame),
        chest_(MakeChestPrint(options, frame)),
        back_(MakeBackPrint(options, frame)) {
    MakeJeansCurves();
  }

  // `texel_m`: the texel's footprint on the surface, metres (fades patterns it cannot hold).
  Vec3f Shade(const Vec3f& p, const Vec3f& n, float texel_m) const {
    const BoneHit hit = NearestBone(f_, p);
    const Limb limb = hit.bone->limb;
    switch (limb) {
      case Limb::kHead:
        return ShadeHead(p, n);
      case Limb::kNeck:
        if (!InNeckOpening(p) && p.y() < f_.neck.y() + 0.03f) return ShadeShirt(p, n, hit);
        return ShadeHead(p, n);
      case Limb::kTorso:
        if (InNeckOpening(p) || p.y() > f_.neck.y() + 0.03f) return ShadeHead(p, n);
        return p.y() >= f_.hem_y ? ShadeShirt(p, n, hit) : ShadeJeans(p, n, hit, texel_m);
      case Limb::kUpperArm:
        return hit.t <= o_.sleeve_fraction ? ShadeShirt(p, n, hit) : ShadeSkin(p);
      case Limb::kForearm:
      case Limb::kHand:
        return ShadeSkin(p);
      case Limb::kThigh:
        return p.y() >= f_.hem_y ? ShadeShirt(p, n, hit) : ShadeJeans(p, n, hit, texel_m);
      case Limb::kShin:
      case Limb::kFoot:
        return p.y() < f_.shoe_top ? ShadeShoe(p, n, hit) : ShadeJeans(p, n, hit, texel_m);
    }
    return ShadeSkin(p);
  }

 private:
  uint32_t seed() const { return o_.seed; }

  // Neck opening of the T-shirt: the part of a cylinder around the neck (wider at the front)
  // above a neckline that is level with the Neck joint at the back and dips 5 cm at the front.
  // Returns an approximate distance to the opening, metres, negative inside it.
  float NeckOpeningDistance(const Vec3f& p) const {
    const float dx = p.x() - f_.neck.x(), dz = p.z() - f_.neck.z();
    const float front = 0.5f * (1.0f + dz / std::max(std::hypot(dx, dz), 1e-6f));  // cos(phi)
    const float radius = 0.064f + 0.022f * front;
    const float neckline_y = f_.neck.y() + 0.005f - 0.055f * front * front * front;
    return std::max(neckline_y - p.y(), std::hypot(dx, dz) - radius);
  }
  bool InNeckOpening(const Vec3f& p) const { return NeckOpeningDistance(p) < 0; }

  Vec3f ShadeSkin(const Vec3f& p) const {
    const float low = NoiseAt(p, 0.02f, seed(), 1), fine = NoiseAt(p, 0.0012f, seed(), 2);
    return ToVec(o_.skin_color) * (0.95f + 0.07f * low + 0.04f * (fine - 0.5f));
  }

  // Trim bands at a boundary: `d` metres into the shirt from its edge. Returns true if painted.
  bool ShadeTrim(float d, Vec3f* out) const {
    const float w = static_cast<float>(o_.trim_width_m);
    if (d < 0 || d > w + 0.0075f) return false;
    if (d < w) {
      *out = ToVec(o_.trim_color);
      return true;
    }
    if (d > w + 0.0030f && d < w + 0.0060f) {
      *out = ToVec(o_.accent_color);
      return true;
    }
    return false;
  }

  Vec3f ShadeShirt(const Vec3f& p, const Vec3f& n, const BoneHit& hit) const {
    // Jersey knit: fine grain and soft folds.
    const float knit = NoiseAt(p, 0.0011f, seed(), 3), folds = NoiseAt(p, 0.05f, seed(), 4);
    const float shade = 0.9f + 0.12f * folds + 0.08f * (knit - 0.5f);
    Vec3f trim;
    // Collar band around the neck opening.
    if (ShadeTrim(NeckOpeningDistance(p), &trim)) {
      return trim * shade;
    }
    // Hem band (torso) and sleeve band (upper arm).
    if (hit.bone->limb == Limb::kUpperArm) {
      const float length = (hit.bone->b - hit.bone->a).norm();
      if (ShadeTrim((static_cast<float>(o_.sleeve_fraction) - hit.t) * length, &trim)) {
        return trim * shade;
      }
    } else if (ShadeTrim(p.y() - f_.hem_y, &trim)) {
      return trim * shade;
    }
    Vec3f color = ToVec(o_.shirt_color);
    if (hit.bone->limb == Limb::kTorso) {
      Vec3f print_color;
      float a = 0;
      if (p.z() > f_.spine1.z() + 0.04f && n.z() > 0.2f)
        a = chest_.Sample(p.x(), p.y(), &print_color);
      if (p.z() < f_.spine1.z() - 0.04f && n.z() < -0.2f)
        a = back_.Sample(p.x(), p.y(), &print_color);
      if (a > 0) color = Mix(color, print_color, a);
    }
    return color * shade;
  }

  // ---- Jeans
  void MakeJeansCurves() {
    const float b = f_.belt_bottom;
    // Front pocket opening: a quarter circle from the waist to the side (x as |x|).
    for (int k = 0; k <= 16; ++k) {
      const float a = kPi + 0.5f * kPi * k / 16.0f;
      front_pocket_.emplace_back(0.172f + 0.092f * std::cos(a), b + 0.092f * std::sin(a));
    }
    // Fly (on the wearer's left, +x): a J from the waistband down and round to the centre.
    fly_ = {{0.034f, b},
            {0.034f, b - 0.075f},
            {0.030f, b - 0.092f},
            {0.018f, b - 0.104f},
            {0.0f, b - 0.110f}};
    // Back pockets (x as |x|) and the V stitch inside them; the yoke seam above them.
    const float top = b - 0.062f;
    back_pocket_ = {{0.030f, top},
                    {0.135f, top},
                    {0.128f, top - 0.098f},
                    {0.083f, top - 0.120f},
                    {0.038f, top - 0.098f}};
    back_pocket_v_ = {{0.040f, top - 0.030f}, {0.083f, top - 0.058f}, {0.125f, top - 0.030f}};
    yoke_ = {{0.0f, b - 0.052f}, {0.19f, b - 0.022f}};
  }

  // Stitch rows at distances `offsets` from a curve at distance d; `along` runs along it.
  bool StitchRows(float d, float along, std::initializer_list<float> offsets) const {
    const float half = 0.5f * static_cast<float>(o_.stitch_width_m);
    for (float offset : offsets) {
      if (std::abs(d - offset) < half && Dash(along)) return true;
    }
    return false;
  }

  Vec3f ShadeJeans(const Vec3f& p, const Vec3f& n, const BoneHit& hit, float texel_m) const {
    const Vec3f stitch = ToVec(o_.stitch_color);
    const Limb limb = hit.bone->limb;
    const bool on_leg = limb == Limb::kThigh || limb == Limb::kShin || limb == Limb::kFoot;
    // Arc length around the leg (0 = outer side, growing toward the front) or around the pelvis
    // (0 = front), and the distances to the side seam and the inseam / centre back seam.
    float arc, side_seam_d, inner_seam_d;
    if (on_leg) {
      const float sign = static_cast<float>(hit.bone->side);
      const float dx = sign * (p.x() - hit.closest.x()), dz = p.z() - hit.closest.z();
      const float phi = std::atan2(dz, dx), r = (p - hit.closest).norm();
      arc = phi * r;
      side_seam_d = phi * r;
      inner_seam_d = (kPi - std::abs(phi)) * r;
    } else {
      const float dx = p.x() - f_.hips.x(), dz = p.z() - f_.hips.z();
      const float phi = std::atan2(dx, dz), r = std::hypot(dx, dz);
      arc = phi * r;
      side_seam_d = (std::abs(phi) - 0.5f * kPi) * r;
      inner_seam_d = (kPi - std::abs(phi)) * r;
    }
    // Denim: blue warp and white weft in a diagonal twill (a smooth profile, so few harmonics
    // alias, faded out where a period spans less than 3 texels), slubby yarns, fine grain, fading.
    const float period = static_cast<float>(o_.twill_period_m);
    const float tri = std::abs(2.0f * Frac((arc + p.y()) / period) - 1.0f);
    const float weft = Clamp01((tri - 0.35f) / 0.5f) * Clamp01(period / texel_m - 2.0f);
    const float slub = ValueNoise2(arc / 0.0009f, p.y() / 0.025f, seed() ^ 0x51u);
    const float grain = NoiseAt(p, 0.0008f, seed(), 5);
    const float fade = NoiseAt(p, 0.08f, seed(), 6);
    Vec3f color = ToVec(o_.jeans_color) * (0.78f + 0.25f * slub + 0.12f * (grain - 0.5f));
    color = Mix(color, Vec3f(215, 205, 195), 0.30f * weft * weft * (3 - 2 * weft) + 0.12f * fade);
    // Outer side seam: a lighter felled band with a stitch row on each side; inseam stitches.
    if (std::abs(side_seam_d) < 0.010f) {
      const float seam = std::abs(side_seam_d);
      if (seam < 0.0006f) return color * 0.55f;
      if (StitchRows(seam, p.y(), {0.0045f})) return stitch;
      color = Mix(color, Vec3f(225, 215, 205), 0.22f);
    }
    if (inner_seam_d < 0.008f) {
      if (inner_seam_d < 0.0006f) return color * 0.55f;
      if (StitchRows(inner_seam_d, p.y(), {0.004f})) return stitch;
    }
    // Hem above the shoes: folded band with a stitch row.
    if (on_leg && p.y() < f_.shoe_top + 0.022f) {
      const float d = p.y() - f_.shoe_top;
      if (StitchRows(d, arc, {0.016f})) return stitch;
      if (d < 0.003f) return color * 0.7f;
      return color * 0.92f;
    }
    // Belt with edge stitching, belt loops and a buckle at the front.
    if (p.y() > f_.belt_bottom && p.y() <= f_.belt_top) return ShadeBelt(p, n, color);
    const float y_belt = p.y() - f_.belt_bottom;                    // < 0 below the belt
    if (StitchRows(-y_belt, arc, {0.003f, 0.030f})) return stitch;  // waistband rows
    if (!on_leg || p.y() > f_.up_leg[0].y() - 0.14f) {
      const Vec2f q(std::abs(p.x() - f_.hips.x()), p.y());
      if (p.z() > f_.hips.z() + 0.03f && n.z() > 0.0f) {
        // Front pockets and fly.
        const float d_pocket = DistanceToPolyline(q, front_pocket_, false);
        if (y_belt < -0.034f || q.x() > 0.06f) {
          if (d_pocket < 0.0007f) return color * 0.45f;
          if (StitchRows(d_pocket, q.x() - p.y(), {0.006f}) &&
              (q - Vec2f(0.172f, f_.belt_bottom)).norm() > 0.092f) {
            return stitch;
          }
        }
        const Vec2f qs(p.x() - f_.hips.x(), p.y());
        const float d_fly = DistanceToPolyline(qs, fly_, false);
        if (y_belt < 0 && StitchRows(d_fly, p.y() + qs.x(), {0.0f})) return stitch;
        if (y_belt < 0 && y_belt > -0.11f && std::abs(qs.x()) < 0.0006f) return color * 0.45f;
      } else if (p.z() < f_.hips.z() - 0.02f && n.z() < 0.0f) {
        // Back pockets with a V stitch, yoke seam.
        const float d_pocket = DistanceToPolyline(q, back_pocket_, true);
        const bool inside = InsidePolygon(q, back_pocket_);
        if (d_pocket < 0.0007f) return color * 0.45f;
        if (inside && StitchRows(d_pocket, q.x() + p.y(), {0.0025f, 0.0060f})) return stitch;
        if (inside &&
            StitchRows(DistanceToPolyline(q, back_pocket_v_, false), q.x(), {0.0f, 0.0035f})) {
          return stitch;
        }
        const float d_yoke = DistanceToPolyline(q, yoke_, false);
        if (d_yoke < 0.0006f) return color * 0.5f;
        if (StitchRows(d_yoke, q.x(), {0.003f, 0.0065f}) && y_belt < 0) return stitch;
      }
    }
    return color;
  }

  Vec3f ShadeBelt(const Vec3f& p, const Vec3f& n, const Vec3f& denim) const {
    const float x = p.x() - f_.hips.x();
    const float grain = NoiseAt(p, 0.0015f, seed(), 7);
    const Vec3f leather = ToVec(o_.belt_color) * (0.85f + 0.3f * grain);
    const float d_edge = std::min(p.y() - f_.belt_bottom, f_.belt_top - p.y());
    const bool front = p.z() > f_.hips.z() + 0.05f && n.z() > 0.3f;
    // Buckle: a metal frame with a prong.
    if (front && std::abs(x) < 0.030f) {
      const Vec3f metal = Vec3f(185, 190, 195) * (0.85f + 0.2f * n.y() + 0.1f * grain);
      if (std::abs(x) > 0.022f || d_edge < 0.004f || std::abs(x) < 0.0018f) return metal;
      return leather * 0.6f;
    }
    // Belt loops: denim strips over the belt.
    const float phi = std::atan2(x, p.z() - f_.hips.z());
    for (float loop : {0.55f, 1.35f, 2.45f, kPi}) {
      if (std::abs(std::abs(phi) - loop) * 0.15f < 0.0065f) return denim * 0.95f;
    }
    if (d_edge < 0.0007f) return leather * 0.5f;
    if (std::abs(d_edge - 0.0028f) < 0.0007f && Dash(phi * 0.15f, 0.005f)) {
      return Vec3f(130, 170, 200);
    }
    return leather;
  }

  // ---- Shoes
  Vec3f ShadeShoe(const Vec3f& p, const Vec3f& n, const BoneHit& hit) const {
    const int s = hit.bone->side > 0 ? 0 : 1;
    const float sign = static_cast<float>(hit.bone->side);
    const Vec3f& ankle = f_.ankle[s];
    const Vec3f& toe = f_.toe[s];
    const float grain = NoiseAt(p, 0.0012f, seed(), 8);
    Vec3f upper = ToVec(o_.shoe_color) * (0.85f + 0.3f * grain);
    const Vec3f white = ToVec(o_.sole_color);
    const float sole_h = static_cast<float>(o_.sole_height_m);
    // Sole: white band with a groove and a dark welt line on top.
    if (p.y() < sole_h) {
      if (std::abs(p.y() - 0.45f * sole_h) < 0.0008f) return white * 0.55f;
      return white * (0.92f + 0.08f * grain);
    }
    if (p.y() < sole_h + 0.0012f) return upper * 0.5f;
    // Local frame of the foot: forward along ankle -> toe, lateral outward.
    const float fz = p.z() - ankle.z();
    const float tx = fz / std::max(toe.z() - ankle.z(), 1e-3f);
    const float axis_x = ankle.x() + (toe.x() - ankle.x()) * std::clamp(tx, 0.0f, 1.5f);
    const float lateral = sign * (p.x() - axis_x);
    // Padded collar at the top edge.
    if (p.y() > f_.shoe_top - 0.006f) return Vec3f(85, 85, 90) * (0.9f + 0.2f * grain);
    // Laces on the instep: criss-cross over a lighter tongue, with eyelets.
    if (n.y() > 0.25f && fz > 0.03f && fz < 0.105f && std::abs(lateral) < 0.021f) {
      const float a = Frac((fz + 0.55f * lateral) / 0.013f);
      const float b = Frac((fz - 0.55f * lateral) / 0.013f);
      if (std::abs(lateral) < 0.015f && (a < 0.2f || b < 0.2f)) return white * 0.95f;
      const float eyelet =
          std::hypot(std::abs(lateral) - 0.018f, (Frac(fz / 0.013f) - 0.5f) * 0.013f);
      if (eyelet < 0.0018f) return Vec3f(190, 190, 190);
      return Vec3f(75, 72, 70) * (0.9f + 0.2f * grain);
    }
    // Side stripe rising toward the heel, on both sides of the shoe.
    if (std::abs(lateral) > 0.022f) {
      const float line_y = sole_h + 0.014f + 0.32f * (0.07f - fz);
      if (fz > -0.02f && fz < 0.09f && std::abs(p.y() - line_y) < 0.0045f) return white;
    }
    // Heel counter.
    if (fz < -0.035f && p.y() < sole_h + 0.035f) return upper * 1.6f;
    return upper;
  }

  // ---- Head: hair, skin, face features
  float HairlineY(const Vec3f& p) const {
    // Azimuth about the middle of the skull, which sits 3 cm in front of the Head joint.
    const float phi =
        std::abs(std::atan2(p.x() - f_.head.x(), p.z() - f_.head.z() - 0.03f)) * 180 / kPi;
    // Hairline height above the Head joint by azimuth (0 = front, 180 = back).
    static constexpr std::array<std::pair<float, float>, 9> kTable = {{{0, 0.117f},
                                                                       {40, 0.110f},
                                                                       {70, 0.095f},
                                                                       {85, 0.084f},
                                                                       {97, 0.087f},
                                                                       {108, 0.088f},
                                                                       {122, 0.050f},
                                                                       {140, 0.010f},
                                                                       {180, 0.002f}}};
    float h = kTable.back().second;
    for (size_t i = 0; i + 1 < kTable.size(); ++i) {
      if (phi <= kTable[i + 1].first) {
        const float t = (phi - kTable[i].first) / (kTable[i + 1].first - kTable[i].first);
        h = kTable[i].second + t * (kTable[i + 1].second - kTable[i].second);
        break;
      }
    }
    return f_.head.y() + h + 0.005f * (NoiseAt(p, 0.004f, seed(), 9) - 0.5f);
  }

  Vec3f ShadeHair(const Vec3f& p) const {
    // Strands run along meridians from the crown: stretched noise, fine across, long along.
    const Vec3f c = f_.head + Vec3f(0, 0.075f, -0.01f);
    const Vec3f v = p - c;
    const float polar = std::acos(std::clamp(v.y() / std::max(v.norm(), 1e-6f), -1.0f, 1.0f));
    const float azimuth = std::atan2(v.x(), v.z());
    const float strands = ValueNoise2(azimuth * 70.0f, polar * 5.0f, seed() ^ 0xA1u);
    const float fine = ValueNoise2(azimuth * 260.0f, polar * 14.0f, seed() ^ 0xA2u);
    return ToVec(o_.hair_color) * (0.55f + 0.6f * strands + 0.35f * (fine - 0.5f));
  }

  Vec3f ShadeHead(const Vec3f& p, const Vec3f& n) const {
    if (p.y() > HairlineY(p)) return ShadeHair(p);
    Vec3f skin = ShadeSkin(p);
    const FaceLayout& L = face_;
    if (p.z() < f_.head.z() + L.front_dz || n.z() < 0.05f) return skin;
    const float x = p.x() - f_.head.x(), ax = std::abs(x), y = p.y() - f_.head.y();
    // Eyebrows: arcs above the eyes, thick toward the nose.
    if (ax > L.brow_x0 && ax < L.brow_x1) {
      const float u = (ax - L.brow_x0) / (L.brow_x1 - L.brow_x0);
      const float centre = L.brow_dy + 0.006f * std::sin(kPi * std::min(1.0f, u * 1.2f));
      if (std::abs(y - centre) < L.brow_half_h * (1.2f - 0.6f * u)) return ShadeHair(p) * 0.9f;
    }
    // Eyes: almond whites with a lash line, iris and pupil.
    const float ex = (ax - L.eye_dx) / L.eye_half_w, ey = (y - L.eye_dy) / L.eye_half_h;
    const float almond = ex * ex + ey * ey * (1.0f + 0.6f * ex * ex);
    if (almond < 1.45f) {
      if (almond > 1.0f) return ey > 0 ? Vec3f(25, 25, 30) : skin * 0.75f;  // lash line / lid
      const float r = std::hypot(ax - L.eye_dx, y - L.eye_dy);
      if (r < L.pupil_r) return Vec3f(10, 10, 10);
      if (r < L.iris_r) return Vec3f(40, 70, 100);
      return Vec3f(235, 240, 245);
    }
    // Nose: shaded sides and dark nostrils.
    const float nx = (ax - L.nostril_dx) / 0.004f, ny = (y - L.nostril_dy) / 0.0028f;
    if (n.y() < -0.1f && nx * nx + ny * ny < 1.0f) return skin * 0.35f;
    if (ax < 0.018f && y > L.nostril_dy && y < L.eye_dy) {
      const float fall = Clamp01((0.018f - ax) / 0.006f) * Clamp01((L.eye_dy - y) / 0.012f);
      skin *= 1.0f - 0.22f * fall * Clamp01((std::abs(n.x()) - 0.3f) * 2.5f);
    }
    // Mouth: red lips with a dark line between them.
    const float mx = x / L.mouth_half_w;
    if (std::abs(mx) < 1.0f) {
      const float half = L.lip_half_h * std::sqrt(1.0f - mx * mx);
      const float dy = y - L.mouth_dy;
      if (std::abs(dy) < 0.0008f + 0.0004f * (1 - mx * mx)) return Vec3f(35, 30, 90);
      if (std::abs(dy) < half) return Vec3f(80, 75, 185) * (dy > 0 ? 0.92f : 1.0f);
    }
    return skin;
  }

  const OutfitOptions& o_;
  const BodyFrame& f_;
  Print chest_, back_;
  FaceLayout face_;
  std::vector<Vec2f> front_pocket_, fly_, back_pocket_, back_pocket_v_, yoke_;
};

}  // namespace

void OutfitOptions::Check() const {
  auto require = [](bool ok, const char* field, const auto& value, const char* rule) {
    if (!ok) VBC_THROW_INPUT("OutfitOptions.{} = {}: {}", field, value, rule);
  };
  require(texture_size >= 64 && texture_size <= 16384, "texture_size", texture_size,
          "must be in [64, 16384]");
  require(chest_text.size() <= 12, "chest_text", chest_text, "at most 12 characters");
  require(back_text.size() <= 4, "back_text", back_text, "at most 4 characters");
  require(padding_texels >= 0 && padding_texels <= 8, "padding_texels", padding_texels,
          "must be in [0, 8]");
  require(hem_above_hips_m >= -0.1 && hem_above_hips_m <= 0.2, "hem_above_hips_m", hem_above_hips_m,
          "must be in [-0.1, 0.2] m");
  require(sleeve_fraction >= 0.05 && sleeve_fraction <= 1, "sleeve_fraction", sleeve_fraction,
          "must be in [0.05, 1]");
  require(trim_width_m >= 0.002 && trim_width_m <= 0.05, "trim_width_m", trim_width_m,
          "must be in [0.002, 0.05] m");
  require(shoe_top_above_ankle_m >= -0.05 && shoe_top_above_ankle_m <= 0.1,
          "shoe_top_above_ankle_m", shoe_top_above_ankle_m, "must be in [-0.05, 0.1] m");
  require(sole_height_m >= 0.005 && sole_height_m <= 0.06, "sole_height_m", sole_height_m,
          "must be in [0.005, 0.06] m");
  require(twill_period_m >= 0.001 && twill_period_m <= 0.02, "twill_period_m", twill_period_m,
          "must be in [0.001, 0.02] m");
  require(stitch_width_m >= 0.0005 && stitch_width_m <= 0.01, "stitch_width_m", stitch_width_m,
          "must be in [0.0005, 0.01] m");
  require(chest_print_width_m >= 0.05 && chest_print_width_m <= 0.4, "chest_print_width_m",
          chest_print_width_m, "must be in [0.05, 0.4] m");
}

cv::Mat PaintSampleOutfit(const OutfitOptions& options, const Mesh& rest_mesh,
                          const std::map<std::string, Vec3d>& joint_heads_in_world) {
  options.Check();
  if (rest_mesh.uvs.size() != rest_mesh.positions.size() || rest_mesh.uvs.empty()) {
    VBC_THROW_INPUT(
        "PaintSampleOutfit: the rest mesh needs one UV per vertex ({} UVs, {} vertices)",
        rest_mesh.uvs.size(), rest_mesh.positions.size());
  }
  const BodyFrame frame = MakeBodyFrame(options, joint_heads_in_world);
  const std::vector<Vec3f> normals =
      rest_mesh.normals.size() == rest_mesh.positions.size()
          ? rest_mesh.normals
          : ComputeVertexNormals(rest_mesh.positions, rest_mesh.faces, rest_mesh.weld);
  const int size = options.texture_size;
  const std::vector<TexelSample> samples =
      RasterizeUvAtlas(rest_mesh, size, options.padding_texels);
  const OutfitPainter painter(options, frame);
  // Surface footprint of one texel on every face, metres.
  std::vector<float> texel_m(rest_mesh.faces.size());
  for (int f = 0; f < rest_mesh.num_faces(); ++f) {
    const Vec3i& face = rest_mesh.faces[f];
    const Vec3f& a = rest_mesh.positions[face[0]];
    const float area_m2 =
        0.5f * (rest_mesh.positions[face[1]] - a).cross(rest_mesh.positions[face[2]] - a).norm();
    const Vec2f ua = rest_mesh.uvs[face[0]] * size, ub = rest_mesh.uvs[face[1]] * size,
                uc = rest_mesh.uvs[face[2]] * size;
    const float area_texels =
        0.5f * std::abs((ub - ua).x() * (uc - ua).y() - (ub - ua).y() * (uc - ua).x());
    texel_m[f] = std::sqrt(area_m2 / std::max(area_texels, 1e-6f));
  }

  // Shade every covered texel from its interpolated rest-pose point and normal.
  cv::Mat3b texture(size, size, cv::Vec3b(0, 0, 0));
  ParallelFor(size, [&](int64_t r) {
    cv::Vec3b* row = texture.ptr<cv::Vec3b>(static_cast<int>(r));
    for (int c = 0; c < size; ++c) {
      const TexelSample& s = samples[static_cast<size_t>(r) * size + c];
      if (s.face < 0) continue;
      const Vec3i& face = rest_mesh.faces[s.face];
      Vec3f p = Vec3f::Zero(), n = Vec3f::Zero();
      for (int k = 0; k < 3; ++k) {
        p += s.bary[k] * rest_mesh.positions[face[k]];
        n += s.bary[k] * normals[face[k]];
      }
      n = n.normalized();
      const Vec3f color = painter.Shade(p, n, texel_m[s.face]);
      for (int k = 0; k < 3; ++k) {
        row[c][k] = static_cast<uint8_t>(std::clamp(std::lround(color[k]), 0L, 255L));
      }
    }
  });
  return texture;
}

}  // namespace vbc
