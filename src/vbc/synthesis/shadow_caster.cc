#include "vbc/synthesis/shadow_caster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "vbc/raster/rasterizer.h"
#include "vbc/studio/shadow_map.h"

namespace vbc::synthesis {

ShadowCaster MakeShadowCaster(const Actor& actor, float cell) {
  ShadowCaster c;
  const std::vector<Vec3f>& rest = actor.mesh.positions;
  std::map<std::array<int, 4>, int> ids;
  c.cluster_of.resize(rest.size());
  for (size_t i = 0; i < rest.size(); ++i) {
    const int part = i < actor.vertex_parts.size() ? actor.vertex_parts[i] : 0;
    const std::array<int, 4> key = {static_cast<int>(std::floor(rest[i].x() / cell)),
                                     static_cast<int>(std::floor(rest[i].y() / cell)),
                                     static_cast<int>(std::floor(rest[i].z() / cell)), part};
    const auto [it, fresh] = ids.emplace(key, static_cast<int>(ids.size()));
    if (fresh) c.cluster_size.push_back(0);
    c.cluster_of[i] = it->second;
    ++c.cluster_size[it->second];
  }
  std::set<std::array<int, 3>> seen;
  for (const Vec3i& f : actor.mesh.faces) {
    const Vec3i k(c.cluster_of[f[0]], c.cluster_of[f[1]], c.cluster_of[f[2]]);
    if (k[0] == k[1] || k[1] == k[2] || k[0] == k[2]) continue;
    std::array<int, 3> sorted = {k[0], k[1], k[2]};
    std::sort(sorted.begin(), sorted.end());
    if (seen.insert(sorted).second) c.faces.push_back(k);
  }
  return c;
}

std::vector<Vec3f> PosedCaster(const ShadowCaster& caster, const std::vector<Vec3f>& positions) {
  std::vector<Vec3f> posed(caster.cluster_size.size(), Vec3f::Zero());
  for (size_t i = 0; i < caster.cluster_of.size(); ++i) posed[caster.cluster_of[i]] += positions[i];
  for (size_t k = 0; k < posed.size(); ++k) posed[k] /= static_cast<float>(caster.cluster_size[k]);
  return posed;
}

std::vector<float> VertexLightVisibility(const ShadowCaster& caster, const std::vector<Vec3f>& positions,
                                         const std::vector<Vec3f>& normals, const Vec3f& to_light) {
  const std::vector<Vec3f> posed = PosedCaster(caster, positions);
  Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
  for (const Vec3f& p : posed) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Vec3f center = 0.5f * (lo + hi);
  float radius = 0;
  for (const Vec3f& p : posed) radius = std::max(radius, (p - center).squaredNorm());
  ShadowMap map;
  RasterBuffers buffers;
  map.Build(to_light, posed, caster.faces, center, std::sqrt(radius), 256, &buffers);
  std::vector<float> visibility(positions.size());
  for (size_t v = 0; v < positions.size(); ++v) {
    visibility[v] = map.Visibility(positions[v], normals[v].normalized(), 0.015f, 1.5f, 0);
  }
  return visibility;
}

}  // namespace vbc::synthesis
