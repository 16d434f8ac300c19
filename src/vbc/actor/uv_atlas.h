// UV atlas of a mesh: which face (and barycentric point on it) every texel of a square texture
// shows. Texel row r, column c has its centre at uv ((c + 0.5) / size, (r + 0.5) / size), v down
// (mesh.h).
#pragma once

#include <vector>

#include "vbc/body/mesh.h"
#include "vbc/geometry/types.h"

namespace vbc {

struct TexelSample {
  int face = -1;
  Vec3f bary = Vec3f::Zero();
};

// Pass 1 gives every texel whose centre lies inside a UV triangle that triangle; pass 2 gives the
// uncovered texels within `padding` texels of a triangle the closest point of the nearest one.
std::vector<TexelSample> RasterizeUvAtlas(const Mesh& mesh, int size, int padding);

}  // namespace vbc
