#include "vbc/actor/uv_atlas.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vbc {
namespace {

// Closest point of triangle (a, b, c) to q, as barycentrics; returns the distance.
float ClosestPointBarycentric(const Vec2f& q, const Vec2f& a, const Vec2f& b, const Vec2f& c,
                              Vec3f* bary) {
  const float area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
  if (std::abs(area) > 1e-12f) {
    const float w0 = ((b - q).x() * (c - q).y() - (b - q).y() * (c - q).x()) / area;
    const float w1 = ((c - q).x() * (a - q).y() - (c - q).y() * (a - q).x()) / area;
    const float w2 = 1.0f - w0 - w1;
    if (w0 >= 0 && w1 >= 0 && w2 >= 0) {
      *bary = Vec3f(w0, w1, w2);
      return 0.0f;
    }
  }
  const std::array<Vec2f, 3> v = {a, b, c};
  float best = 1e30f;
  for (int e = 0; e < 3; ++e) {
    const Vec2f& p0 = v[e];
    const Vec2f& p1 = v[(e + 1) % 3];
    const Vec2f d = p1 - p0;
    const float t = std::clamp((q - p0).dot(d) / std::max(d.squaredNorm(), 1e-20f), 0.0f, 1.0f);
    const float dist = (q - (p0 + t * d)).norm();
    if (dist < best) {
      best = dist;
      Vec3f w = Vec3f::Zero();
      w[e] = 1.0f - t;
      w[(e + 1) % 3] = t;
      *bary = w;
    }
  }
  return best;
}

}  // namespace

std::vector<TexelSample> RasterizeUvAtlas(const Mesh& mesh, int size, int padding) {
  std::vector<TexelSample> samples(static_cast<size_t>(size) * size);
  std::vector<float> distance(samples.size(), 1e30f);
  auto texel_of = [&](const Vec2f& uv) { return Vec2f(uv.x() * size, uv.y() * size); };
  for (int pass = 0; pass < 2; ++pass) {
    const float reach = pass == 0 ? 0.0f : static_cast<float>(padding);
    if (pass == 1 && padding == 0) break;
    for (int f = 0; f < mesh.num_faces(); ++f) {
      const Vec3i& face = mesh.faces[f];
      const Vec2f a = texel_of(mesh.uvs[face[0]]);
      const Vec2f b = texel_of(mesh.uvs[face[1]]);
      const Vec2f c = texel_of(mesh.uvs[face[2]]);
      const Vec2f lo = a.cwiseMin(b).cwiseMin(c).array() - reach;
      const Vec2f hi = a.cwiseMax(b).cwiseMax(c).array() + reach;
      const int c0 = std::max(0, static_cast<int>(std::floor(lo.x() - 0.5f)));
      const int c1 = std::min(size - 1, static_cast<int>(std::ceil(hi.x() - 0.5f)));
      const int r0 = std::max(0, static_cast<int>(std::floor(lo.y() - 0.5f)));
      const int r1 = std::min(size - 1, static_cast<int>(std::ceil(hi.y() - 0.5f)));
      for (int r = r0; r <= r1; ++r) {
        for (int col = c0; col <= c1; ++col) {
          const size_t i = static_cast<size_t>(r) * size + col;
          if (pass == 1 && distance[i] == 0.0f) continue;
          Vec3f bary = Vec3f::Zero();
          const float d = ClosestPointBarycentric(Vec2f(col + 0.5f, r + 0.5f), a, b, c, &bary);
          if (pass == 0 ? d == 0.0f && samples[i].face < 0 : d <= reach && d < distance[i]) {
            samples[i] = {f, bary};
            distance[i] = d;
          }
        }
      }
    }
  }
  return samples;
}

}  // namespace vbc
