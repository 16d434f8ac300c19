// Relighting (an addition to the paper; lighting.h), one object for every stage that copies
// colours: a colour copied from a source is multiplied by the studio lighting's irradiance at its
// surface point in the target pose over that in the source's pose (normal and self-shadow from
// the main light), and divided by the source camera's colour response. Without a valid lighting
// model every gain is 1 and nothing is relit.
#pragma once

#include <vector>

#include "vbc/body/actor.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/mesh_view.h"
#include "vbc/synthesis/shadow_caster.h"

namespace vbc::synthesis {

// A per-vertex value at pixel (x, y) of `view` (on the mesh: face_id >= 0; the view has
// barycentrics), interpolated over its facet.
inline Vec3f InterpolateAt(const Actor& actor, const MeshView& view, const std::vector<Vec3f>& values, int x, int y) {
  const int i = y * view.width + x;
  const Vec3i& face = actor.mesh.faces[view.buffers.face_id[i]];
  const Vec2f& b = view.buffers.barycentrics[i];
  return (1 - b.x() - b.y()) * values[face[0]] + b.x() * values[face[1]] + b.y() * values[face[2]];
}

// The vertex's body part for per-part lighting, or -1.
int LightingPart(const Actor& actor, int vertex);

class Relighter {
 public:
  Relighter() = default;  // relights nothing
  // `actor` and `caster` must outlive the relighter; gains are clamped to [1 / max_gain, max_gain].
  Relighter(LightingModel model, const Actor* actor, const ShadowCaster* caster, double max_gain);

  // Whether colours are relit (a valid lighting model).
  bool enabled() const { return model_.valid(); }
  const LightingModel& model() const { return model_; }
  float max_gain() const { return max_gain_; }

  // Per vertex of a posed view, the lighting's irradiance (with the main light's visibility when
  // the model has a self-shadow term); empty when relighting is off.
  std::vector<Vec3f> VertexIrradiance(const MeshView& view) const;

  // The gain from irradiance `from` (the source's pose) to `to` (the target's) of a colour seen by
  // database camera `camera`.
  Vec3f GainOf(const Vec3f& to, const Vec3f& from, int camera) const {
    return model_.GainOf(to, from, camera, max_gain_);
  }

  // Relighting gain of target pixel (x, y) of `target` (on the query mesh, with irradiance) for a
  // colour copied from a source seen by database camera `camera`: the irradiance of its surface
  // point in the target pose over that in the source's (per-vertex irradiances, interpolated over
  // the pixel's facet).
  Vec3f GainAt(const MeshView& target, const std::vector<Vec3f>& source_irradiance, int camera, int x, int y) const {
    return GainOf(InterpolateAt(*actor_, target, target.irradiance, x, y),
                  InterpolateAt(*actor_, target, source_irradiance, x, y), camera);
  }

 private:
  LightingModel model_;
  const Actor* actor_ = nullptr;
  const ShadowCaster* caster_ = nullptr;
  float max_gain_ = 2.0f;
};

}  // namespace vbc::synthesis
