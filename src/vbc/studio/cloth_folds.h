// Pose-dependent cloth folds and crease darkening of the studio (DESIGN.md §6).
//
// Fold sites: both elbows, knees, hips and shoulders, and the waist. Each site has
//  - a bend: the angle between the rest and the posed direction of a bone (elbow -> wrist for the
//    elbow) measured in the frame of the joint above it (the upper arm), so twisting and moving
//    the whole limb do not count, only bending at the site; and the bend direction (toward which
//    the bone turned), the concave side of the bend;
//  - a rest axis (elbow -> wrist) and a window along it around the site's centre, half-width
//    StudioOptions::fold_window x the bone length, restricted to the vertices of the two body parts
//    meeting there and, radially, to the limb (which excludes the other half of the torso at hips
//    and shoulders).
// Per vertex, from the rest pose only: its site, a weight (window x radial falloff), its stripe
// phase (rest coordinate along the axis / fold period, plus a wobble around the limb), and its
// radial direction in the site frame. Per pose: amplitude = weight x f(bend) x (more on the
// inside of the bend), crease = narrow weight x g(bend) x inside, and the rest axis carried by the
// vertex's skinning transform (the direction along which the stripes vary, for the normal tilt).
// So the stripes are fixed on the cloth and their strength follows the bend smoothly over time.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "vbc/body/actor.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct StudioOptions;

class ClothFolds {
 public:
  ClothFolds(const StudioOptions& options, const Actor& actor);

  // Per-vertex amplitude and crease (resized to the vertex count) and the posed stripe axis
  // (unit, world) of vertices with a nonzero amplitude. `skinning` is SkinningTransforms(pose).
  void Compute(const Pose& pose, const std::vector<Affine3f>& skinning,
               std::vector<float>* amplitude, std::vector<float>* crease,
               std::vector<Vec3f>* axis_in_world) const;

  // Stripe phase in cycles of every vertex (rest coordinates; constant over time).
  const std::vector<float>& phase() const { return phase_; }

  // Faces whose corners do not all belong to one site (window and part borders, overlapping
  // windows). Interpolating the corners' own phases there would squeeze many stripes into one
  // triangle, so such a face uses the phases of its dominant site at all three corners and the
  // fold state of the corners of that site only (the others count as amplitude 0).
  struct MixedFace {
    float phase[3];         // cycles, w.r.t. the face's site
    bool same_site[3];      // corner belongs to the face's site
  };
  // Per face: index into mixed_faces(), or -1 when all corners share a site (or none has one).
  const std::vector<int>& face_mixed() const { return face_mixed_; }
  const std::vector<MixedFace>& mixed_faces() const { return mixed_faces_; }
  // Fold site of every vertex (-1 = none) and the site names ("left_elbow", "waist", ...).
  const std::vector<int8_t>& site() const { return site_; }
  const std::string& SiteName(int site) const { return sites_[site].name; }
  int num_sites() const { return static_cast<int>(sites_.size()); }
  // The bend of a site in a pose, degrees.
  double BendDeg(int site, const std::vector<Rigid3d>& world_from_joint) const;

 private:
  struct Site {
    std::string name;
    int bend_from = -1, bend_to = -1, frame = -1;  // skeleton joints
    Vec3d rest_dir_in_frame = Vec3d::UnitY();      // unit bone direction at rest, frame coords
    Vec3f axis_rest = Vec3f::UnitY();              // unit stripe axis, rest world
    Vec3f center = Vec3f::Zero();                  // window centre, rest world
    Vec3f e1 = Vec3f::UnitX(), e2 = Vec3f::UnitZ();  // basis around the axis (wobble angle)
    float wobble_phase = 0;
  };
  // Stripe phase (cycles) of a rest point w.r.t. a site.
  float Phase(const Site& site, const Vec3f& point_in_rest) const;
  // Bend (radians) and unit bend direction in frame coordinates (zero when straight).
  void Bend(const Site& site, const std::vector<Rigid3d>& world_from_joint, double* angle,
            Vec3d* direction) const;

  const Actor& actor_;
  float fold_strength_, fold_outside_, crease_darkening_;
  float fold_min_bend_, fold_full_bend_, crease_min_bend_, crease_full_bend_;  // radians
  std::vector<Site> sites_;
  std::vector<int8_t> site_;
  std::vector<float> weight_;         // window x radial falloff, [0, 1]
  std::vector<float> crease_weight_;  // narrower window, [0, 1]
  std::vector<float> phase_;          // cycles
  std::vector<Vec3f> radial_in_frame_;
  std::vector<int> face_mixed_;
  std::vector<MixedFace> mixed_faces_;
  float fold_period_m_;
};

}  // namespace vbc
