#include "vbc/synthesis/relighting.h"

namespace vbc::synthesis {

int LightingPart(const Actor& actor, int vertex) {
  const uint8_t p = actor.vertex_parts[vertex];
  return p < kNumBodyParts ? p : -1;
}

Relighter::Relighter(LightingModel model, const Actor* actor, const ShadowCaster* caster, double max_gain)
    : model_(std::move(model)), actor_(actor), caster_(caster), max_gain_(static_cast<float>(max_gain)) {}

std::vector<Vec3f> Relighter::VertexIrradiance(const MeshView& view) const {
  if (!model_.valid()) return {};
  std::vector<float> visibility;
  if (model_.has_shadow_term())
    visibility = VertexLightVisibility(*caster_, view.positions, view.normals, model_.to_light());
  std::vector<Vec3f> irradiance(view.normals.size());
  for (size_t v = 0; v < irradiance.size(); ++v)
    irradiance[v] = model_.Irradiance(view.normals[v], visibility.empty() ? 1.0f : visibility[v],
                                      LightingPart(*actor_, static_cast<int>(v)));
  return irradiance;
}

}  // namespace vbc::synthesis
