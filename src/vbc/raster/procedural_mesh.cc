#include "vbc/raster/procedural_mesh.h"

#include <cmath>
#include <numbers>

#include "vbc/util/exception.h"

namespace vbc {

void AppendEllipsoid(const Vec3f& center, const Vec3f& radii, const Vec3f& axis, int rings,
                     int segments, uint8_t label, LabeledMesh* mesh) {
  VBC_CHECK_GE(rings, 2);
  VBC_CHECK_GE(segments, 3);
  VBC_CHECK(axis.norm() > 0);
  // Local frame: y along the axis, x and z completing a right-handed basis.
  const Vec3f y = axis.normalized();
  const Vec3f helper = std::abs(y.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitZ();
  const Vec3f z = helper.cross(y).normalized();
  const Vec3f x = y.cross(z);
  const int base = static_cast<int>(mesh->positions.size());
  const auto point = [&](double theta, double phi) {
    // theta from the +y pole, phi around y from +z toward +x.
    const float s = static_cast<float>(std::sin(theta)), c = static_cast<float>(std::cos(theta));
    const float sp = static_cast<float>(std::sin(phi)), cp = static_cast<float>(std::cos(phi));
    return Vec3f(center + radii.x() * s * sp * x + radii.y() * c * y + radii.z() * s * cp * z);
  };

  // Vertices: north pole, (rings - 1) rings of `segments`, south pole.
  const double pi = std::numbers::pi;
  mesh->positions.push_back(point(0, 0));
  for (int r = 1; r < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      mesh->positions.push_back(point(pi * r / rings, 2 * pi * k / segments));
    }
  }
  mesh->positions.push_back(point(pi, 0));
  const int north = base, south = base + 1 + (rings - 1) * segments;
  const auto ring_vertex = [&](int r, int k) { return base + 1 + (r - 1) * segments + k % segments; };

  // Faces, CCW seen from outside: phi turns from +z toward +x, i.e. CCW seen from +y.
  for (int k = 0; k < segments; ++k) {
    mesh->faces.emplace_back(north, ring_vertex(1, k), ring_vertex(1, k + 1));
  }
  for (int r = 1; r + 1 < rings; ++r) {
    for (int k = 0; k < segments; ++k) {
      const int a = ring_vertex(r, k), b = ring_vertex(r, k + 1);
      const int c = ring_vertex(r + 1, k), d = ring_vertex(r + 1, k + 1);
      mesh->faces.emplace_back(a, c, d);
      mesh->faces.emplace_back(a, d, b);
    }
  }
  for (int k = 0; k < segments; ++k) {
    mesh->faces.emplace_back(south, ring_vertex(rings - 1, k + 1), ring_vertex(rings - 1, k));
  }
  mesh->face_labels.resize(mesh->faces.size(), label);
}

LabeledMesh MakeProceduralBody(int rings, int segments) {
  LabeledMesh mesh;
  // A part spanning the segment from a to b with the given thickness radius.
  const auto limb = [&](const Vec3f& a, const Vec3f& b, float radius, uint8_t label) {
    const Vec3f axis = b - a;
    AppendEllipsoid(0.5f * (a + b), Vec3f(radius, 0.5f * axis.norm() + 0.3f * radius, radius),
                    axis, rings, segments, label, &mesh);
  };
  const auto blob = [&](const Vec3f& center, const Vec3f& radii, uint8_t label) {
    AppendEllipsoid(center, radii, Vec3f::UnitY(), rings, segments, label, &mesh);
  };
  // Labels follow BodyPart: head, neck, chest, abdomen, left arm (3), right arm (3),
  // left leg (3), right leg (3).
  blob({0, 1.59f, 0.01f}, {0.085f, 0.115f, 0.10f}, 0);
  blob({0, 1.46f, 0}, {0.05f, 0.06f, 0.05f}, 1);
  blob({0, 1.26f, 0}, {0.17f, 0.17f, 0.11f}, 2);
  blob({0, 0.99f, 0}, {0.15f, 0.15f, 0.10f}, 3);
  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;  // left = +X
    const uint8_t arm = side == 0 ? 4 : 7, leg = side == 0 ? 10 : 13;
    const Vec3f shoulder(sx * 0.21f, 1.39f, 0), elbow(sx * 0.26f, 1.12f, -0.01f);
    const Vec3f wrist(sx * 0.29f, 0.87f, 0.03f), fingertips(sx * 0.30f, 0.71f, 0.04f);
    limb(shoulder, elbow, 0.05f, arm);
    limb(elbow, wrist, 0.04f, arm + 1);
    limb(wrist, fingertips, 0.035f, arm + 2);
    const Vec3f hip(sx * 0.09f, 0.88f, 0), knee(sx * 0.10f, 0.48f, 0.01f);
    const Vec3f ankle(sx * 0.10f, 0.09f, -0.01f), toe(sx * 0.11f, 0.03f, 0.17f);
    limb(hip, knee, 0.075f, leg);
    limb(knee, ankle, 0.055f, leg + 1);
    limb(Vec3f(ankle.x(), 0.05f, -0.04f), toe, 0.04f, leg + 2);
  }
  return mesh;
}

}  // namespace vbc
