// Procedural closed meshes for tests and benchmarks of the raster stage: tessellated ellipsoids and
// a ~1.7 m stand-in human made of one ellipsoid per body part. Faces wind counter-clockwise seen
// from outside (the front-face convention of rasterizer.h).
#pragma once

#include <cstdint>
#include <vector>

#include "vbc/geometry/types.h"

namespace vbc {

// A triangle mesh with one label per face.
struct LabeledMesh {
  std::vector<Vec3f> positions;
  std::vector<Vec3i> faces;
  std::vector<uint8_t> face_labels;
};

// Appends a UV-tessellated ellipsoid: `rings` >= 2 latitude bands, `segments` >= 3 longitudes,
// 2 * segments * (rings - 1) triangles. The ellipsoid's local y axis (radius radii.y()) is along
// `axis` (any nonzero vector); x and z radii lie in the perpendicular plane.
void AppendEllipsoid(const Vec3f& center, const Vec3f& radii, const Vec3f& axis, int rings,
                     int segments, uint8_t label, LabeledMesh* mesh);

// A human-sized closed mesh in the vbc world convention (metres, +Y up, feet on y = 0, facing +Z,
// left = +X): 16 ellipsoids labelled with the 16 BodyPart values (head = 0 ... right foot = 15).
// `rings` x `segments` per part; the default 32 x 32 gives 16 * 1984 = 31744 triangles.
LabeledMesh MakeProceduralBody(int rings = 32, int segments = 32);

}  // namespace vbc
