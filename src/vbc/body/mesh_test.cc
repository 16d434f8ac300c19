#include "vbc/body/mesh.h"

#include <gtest/gtest.h>

namespace vbc {
namespace {

// The unit cube, 12 triangles counter-clockwise seen from outside.
Mesh Cube() {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.positions.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  // Quads (a, b, c, d) counter-clockwise from outside, split into (a, b, c) and (a, c, d).
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  m.weld = WeldByPosition(m.positions);
  return m;
}

// Every face's normal points away from the cube's centre (the test's own premise).
TEST(ClosedSurfaceFaces, TheCubeIsOrientedOutward) {
  const Mesh m = Cube();
  for (const Vec3i& f : m.faces) {
    const Vec3f a = m.positions[f[0]], b = m.positions[f[1]], c = m.positions[f[2]];
    EXPECT_GT((b - a).cross(c - a).dot((a + b + c) / 3 - Vec3f(0.5f, 0.5f, 0.5f)), 0);
  }
}

TEST(ClosedSurfaceFaces, AClosedOrientedSurfaceIsClosed) {
  EXPECT_EQ(ClosedSurfaceFaces(Cube()), std::vector<uint8_t>(12, 1));
}

TEST(ClosedSurfaceFaces, UvSeamsDoNotOpenTheSurface) {
  // Vertex 0 split in two (a UV seam): the faces of one quad use the copy.
  Mesh m = Cube();
  m.positions.push_back(m.positions[0]);
  m.faces[0][0] = 8;
  m.faces[1][0] = 8;
  m.weld = WeldByPosition(m.positions);
  EXPECT_EQ(ClosedSurfaceFaces(m), std::vector<uint8_t>(12, 1));
}

TEST(ClosedSurfaceFaces, AHoleOrAFlippedFaceOpensTheWholeComponentOnly) {
  Mesh holed = Cube();
  holed.faces.pop_back();
  EXPECT_EQ(ClosedSurfaceFaces(holed), std::vector<uint8_t>(11, 0));

  Mesh flipped = Cube();
  std::swap(flipped.faces[3][1], flipped.faces[3][2]);
  EXPECT_EQ(ClosedSurfaceFaces(flipped), std::vector<uint8_t>(12, 0));

  // A closed cube beside an open square: only the square's faces are open.
  Mesh both = Cube();
  for (int i = 0; i < 4; ++i) both.positions.emplace_back(3 + (i & 1), (i >> 1) & 1, 0);
  both.faces.emplace_back(8, 9, 11);
  both.faces.emplace_back(8, 11, 10);
  both.weld = WeldByPosition(both.positions);
  std::vector<uint8_t> expected(14, 1);
  expected[12] = expected[13] = 0;
  EXPECT_EQ(ClosedSurfaceFaces(both), expected);
}

}  // namespace
}  // namespace vbc
