#include "vbc/studio/cloth_folds.h"

#include <algorithm>
#include <cmath>

#include "vbc/body/body_parts.h"
#include "vbc/studio/appearance.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

namespace {

using CJ = CanonicalJoint;
using BP = BodyPart;

// A fold site in canonical joints: the bend of bone (bend_from -> bend_to) in the frame of `frame`;
// the window on axis (axis_from -> axis_to) centred at axis_from + center_t (axis_to - axis_from);
// vertices of `limb` (whose radius limits the window radially) and `other`.
struct SiteSpec {
  const char* name;
  CJ bend_from, bend_to, frame;
  CJ axis_from, axis_to;
  float center_t;
  BP limb, other;
};

const SiteSpec kSites[] = {
    {"left_elbow", CJ::kLeftElbow, CJ::kLeftWrist, CJ::kLeftShoulder, CJ::kLeftElbow, CJ::kLeftWrist, 0, BP::kLeftForearm, BP::kLeftUpperArm},
    {"right_elbow", CJ::kRightElbow, CJ::kRightWrist, CJ::kRightShoulder, CJ::kRightElbow, CJ::kRightWrist, 0, BP::kRightForearm, BP::kRightUpperArm},
    {"left_knee", CJ::kLeftKnee, CJ::kLeftAnkle, CJ::kLeftHip, CJ::kLeftKnee, CJ::kLeftAnkle, 0, BP::kLeftShin, BP::kLeftThigh},
    {"right_knee", CJ::kRightKnee, CJ::kRightAnkle, CJ::kRightHip, CJ::kRightKnee, CJ::kRightAnkle, 0, BP::kRightShin, BP::kRightThigh},
    {"left_hip", CJ::kLeftHip, CJ::kLeftKnee, CJ::kPelvis, CJ::kLeftHip, CJ::kLeftKnee, 0, BP::kLeftThigh, BP::kAbdomen},
    {"right_hip", CJ::kRightHip, CJ::kRightKnee, CJ::kPelvis, CJ::kRightHip, CJ::kRightKnee, 0, BP::kRightThigh, BP::kAbdomen},
    {"left_shoulder", CJ::kLeftShoulder, CJ::kLeftElbow, CJ::kChest, CJ::kLeftShoulder, CJ::kLeftElbow, 0, BP::kLeftUpperArm, BP::kChest},
    {"right_shoulder", CJ::kRightShoulder, CJ::kRightElbow, CJ::kChest, CJ::kRightShoulder, CJ::kRightElbow, 0, BP::kRightUpperArm, BP::kChest},
    {"waist", CJ::kChest, CJ::kNeck, CJ::kPelvis, CJ::kPelvis, CJ::kChest, 0.5f, BP::kAbdomen, BP::kChest},
};

// Radial falloff: full weight up to kRadialFull x the limb radius, none beyond kRadialZero x.
constexpr float kRadialFull = 1.0f;
constexpr float kRadialZero = 1.4f;
// The crease window is this fraction of the fold window.
constexpr float kCreaseWindow = 0.55f;

float SmoothStep(float edge0, float edge1, float x) {
  const float t = std::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}

// Window: 1 for |x| <= 0.4, smoothly down to 0 at |x| = 1.
float Bump(float x) { return 1 - SmoothStep(0.4f, 1.0f, std::abs(x)); }

float Radians(float deg) { return deg * static_cast<float>(M_PI) / 180.0f; }

}  // namespace

ClothFolds::ClothFolds(const StudioOptions& options, const Actor& actor)
    : actor_(actor),
      fold_strength_(options.fold_strength),
      fold_outside_(options.fold_outside),
      crease_darkening_(options.crease_darkening),
      fold_min_bend_(Radians(options.fold_min_bend_deg)),
      fold_full_bend_(Radians(options.fold_full_bend_deg)),
      crease_min_bend_(Radians(options.crease_min_bend_deg)),
      crease_full_bend_(Radians(options.crease_full_bend_deg)),
      fold_period_m_(options.fold_period_m) {
  const Mesh& mesh = actor.mesh;
  const int n = mesh.num_vertices();
  VBC_CHECK_EQ(static_cast<int>(actor.vertex_parts.size()), n);
  site_.assign(n, -1);
  weight_.assign(n, 0.f);
  crease_weight_.assign(n, 0.f);
  phase_.assign(n, 0.f);
  radial_in_frame_.assign(n, Vec3f::Zero());

  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  auto joint = [&](CJ c) { return actor.canonical_joints[static_cast<int>(c)]; };
  for (const SiteSpec& spec : kSites) {
    Site site;
    site.name = spec.name;
    site.bend_from = joint(spec.bend_from);
    site.bend_to = joint(spec.bend_to);
    site.frame = joint(spec.frame);
    const Mat3d frame_from_world = rest[site.frame].linear().transpose();
    const Vec3d bone = rest[site.bend_to].translation() - rest[site.bend_from].translation();
    const Vec3d a0 = rest[joint(spec.axis_from)].translation();
    const Vec3d a1 = rest[joint(spec.axis_to)].translation();
    const double length = (a1 - a0).norm();
    if (bone.norm() < 1e-6 || length < 1e-6) continue;  // degenerate skeleton: no folds here
    site.rest_dir_in_frame = (frame_from_world * bone).normalized();
    const Vec3f axis = ((a1 - a0) / length).cast<float>();
    site.axis_rest = axis;
    const Vec3f center = (a0 + spec.center_t * (a1 - a0)).cast<float>();
    const float half_window = options.fold_window * static_cast<float>(length);
    // Basis around the axis for the wobble angle.
    const Vec3f helper = std::abs(axis.y()) < 0.9f ? Vec3f::UnitY() : Vec3f::UnitX();
    const Vec3f e1 = axis.cross(helper).normalized();
    const Vec3f e2 = axis.cross(e1);
    site.center = center;
    site.e1 = e1;
    site.e2 = e2;

    // Limb radius: 90th percentile of the limb part's radial distances inside the window.
    std::vector<float> radii;
    for (int v = 0; v < n; ++v) {
      if (actor.vertex_parts[v] != static_cast<uint8_t>(spec.limb)) continue;
      const Vec3f d = mesh.positions[v] - center;
      const float s = d.dot(axis);
      if (std::abs(s) < half_window) radii.push_back((d - s * axis).norm());
    }
    if (radii.empty()) continue;
    std::nth_element(radii.begin(), radii.begin() + radii.size() * 9 / 10, radii.end());
    const float limb_radius = std::max(0.01f, radii[radii.size() * 9 / 10]);

    const int index = static_cast<int>(sites_.size());
    site.wobble_phase = 1.7f * index;
    for (int v = 0; v < n; ++v) {
      const uint8_t part = actor.vertex_parts[v];
      if (part != static_cast<uint8_t>(spec.limb) && part != static_cast<uint8_t>(spec.other))
        continue;
      const Vec3f d = mesh.positions[v] - center;
      const float s = d.dot(axis);
      const Vec3f radial = d - s * axis;
      const float r = radial.norm();
      const float w = Bump(s / half_window) *
                      (1 - SmoothStep(kRadialFull * limb_radius, kRadialZero * limb_radius, r));
      if (w <= weight_[v]) continue;  // the vertex belongs to the site with the largest weight
      site_[v] = static_cast<int8_t>(index);
      weight_[v] = w;
      crease_weight_[v] = Bump(s / (kCreaseWindow * half_window)) *
                          (1 - SmoothStep(kRadialFull * limb_radius, kRadialZero * limb_radius, r));
      phase_[v] = Phase(site, mesh.positions[v]);
      radial_in_frame_[v] =
          r > 1e-6f ? (frame_from_world.cast<float>() * (radial / r)).eval() : Vec3f::Zero();
    }
    sites_.push_back(site);
  }

  // Faces with corners of different sites: phases of the dominant site at every corner.
  face_mixed_.assign(mesh.num_faces(), -1);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3i& t = mesh.faces[f];
    if (site_[t[0]] == site_[t[1]] && site_[t[1]] == site_[t[2]]) continue;
    int best = 0;
    for (int k = 1; k < 3; ++k) {
      if (weight_[t[k]] > weight_[t[best]]) best = k;
    }
    const int face_site = site_[t[best]];
    MixedFace mixed;
    for (int k = 0; k < 3; ++k) {
      mixed.same_site[k] = site_[t[k]] == face_site;
      mixed.phase[k] = mixed.same_site[k] ? phase_[t[k]] : Phase(sites_[face_site], mesh.positions[t[k]]);
    }
    face_mixed_[f] = static_cast<int>(mixed_faces_.size());
    mixed_faces_.push_back(mixed);
  }
}

float ClothFolds::Phase(const Site& site, const Vec3f& point_in_rest) const {
  const Vec3f d = point_in_rest - site.center;
  const float s = d.dot(site.axis_rest);
  const Vec3f radial = d - s * site.axis_rest;
  const float theta = std::atan2(radial.dot(site.e2), radial.dot(site.e1));
  return s / fold_period_m_ + 0.22f * std::sin(2 * theta + site.wobble_phase) +
         0.09f * std::sin(3 * theta + 2 * site.wobble_phase);
}

void ClothFolds::Bend(const Site& site, const std::vector<Rigid3d>& world_from_joint,
                      double* angle, Vec3d* direction) const {
  const Vec3d bone = world_from_joint[site.bend_to].translation() -
                     world_from_joint[site.bend_from].translation();
  const Vec3d dir = world_from_joint[site.frame].linear().transpose() * bone.normalized();
  const double c = std::clamp(dir.dot(site.rest_dir_in_frame), -1.0, 1.0);
  *angle = std::acos(c);
  const Vec3d perp = dir - c * site.rest_dir_in_frame;
  *direction = perp.norm() > 1e-9 ? (perp / perp.norm()).eval() : Vec3d::Zero();
}

double ClothFolds::BendDeg(int site, const std::vector<Rigid3d>& world_from_joint) const {
  double angle;
  Vec3d direction;
  Bend(sites_[site], world_from_joint, &angle, &direction);
  return angle * 180 / M_PI;
}

void ClothFolds::Compute(const Pose& pose, const std::vector<Affine3f>& skinning,
                         std::vector<float>* amplitude, std::vector<float>* crease,
                         std::vector<Vec3f>* axis_in_world) const {
  const int n = static_cast<int>(site_.size());
  amplitude->assign(n, 0.f);
  crease->assign(n, 0.f);
  axis_in_world->assign(n, Vec3f::Zero());
  if (fold_strength_ <= 0 && crease_darkening_ <= 0) return;

  // Per site: fold and crease strength from the bend, and the bend direction.
  const std::vector<Rigid3d> world = ForwardKinematics(actor_.skeleton, pose);
  struct SiteState {
    float fold, crease;
    Vec3f direction;
  };
  std::vector<SiteState> state(sites_.size());
  for (size_t k = 0; k < sites_.size(); ++k) {
    double angle;
    Vec3d direction;
    Bend(sites_[k], world, &angle, &direction);
    const float a = static_cast<float>(angle);
    state[k].fold = fold_strength_ * SmoothStep(fold_min_bend_, fold_full_bend_, a);
    state[k].crease = crease_darkening_ * SmoothStep(crease_min_bend_, crease_full_bend_, a);
    state[k].direction = direction.cast<float>();
  }

  // Per vertex: inside-of-the-bend weighting and the skinned stripe axis.
  const SkinWeights& weights = actor_.weights;
  ParallelForRange(n, 4096, [&](int64_t begin, int64_t end) {
    for (int64_t v = begin; v < end; ++v) {
      const int k = site_[v];
      if (k < 0) continue;
      const SiteState& s = state[k];
      if (s.fold <= 0 && s.crease <= 0) continue;
      const float inside = std::max(0.f, radial_in_frame_[v].dot(s.direction));
      (*amplitude)[v] = weight_[v] * s.fold * (fold_outside_ + (1 - fold_outside_) * inside);
      (*crease)[v] = crease_weight_[v] * s.crease * inside;
      Vec3f axis = Vec3f::Zero();
      for (int i = 0; i < kMaxInfluences; ++i) {
        const float w = weights.weights[v][i];
        if (w > 0) axis += w * (skinning[weights.joints[v][i]].linear() * sites_[k].axis_rest);
      }
      const float norm = axis.norm();
      (*axis_in_world)[v] = norm > 1e-9f ? (axis / norm).eval() : sites_[k].axis_rest;
    }
  });
}

}  // namespace vbc
