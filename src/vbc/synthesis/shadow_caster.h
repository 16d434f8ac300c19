// The shadow caster of synthesis: a coarse copy of the actor's mesh that casts its shadows, on
// the actor itself (the relighting's self-shadow term) and on the floor (ground_shadows.h).
#pragma once

#include <vector>

#include "vbc/body/actor.h"

namespace vbc::synthesis {

// Grid cell of the shadow caster's vertex clusters, metres: the shadow is blurred over more than
// this, and the caster has about a quarter of the mesh's faces.
constexpr float kShadowCasterCellM = 0.02f;

// The shadow caster: the rest mesh's vertices clustered on a grid of `cell` metres within each
// body part (a cluster never joins two parts, which separate in other poses), and the faces whose
// corners fall into three different clusters. Posed, a cluster sits at its vertices' mean.
struct ShadowCaster {
  std::vector<int> cluster_of;          // per mesh vertex
  std::vector<int> cluster_size;
  std::vector<Vec3i> faces;             // over clusters
};

ShadowCaster MakeShadowCaster(const Actor& actor, float cell);

// The caster posed with the mesh at `positions`: each cluster at its vertices' mean.
std::vector<Vec3f> PosedCaster(const ShadowCaster& caster, const std::vector<Vec3f>& positions);

// Per vertex, the visibility of the main light (toward `to_light`, world) on the mesh posed at
// `positions`: a 256 x 256 shadow map of the shadow caster (vertex clusters, a quarter of the
// faces) over its bounding sphere, bilinear lookups.
std::vector<float> VertexLightVisibility(const ShadowCaster& caster, const std::vector<Vec3f>& positions,
                                         const std::vector<Vec3f>& normals, const Vec3f& to_light);

}  // namespace vbc::synthesis
