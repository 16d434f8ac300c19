#include "vbc/body/bone_heat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

const Vec3d kNoTail = Vec3d::Constant(std::numeric_limits<double>::quiet_NaN());

// Weight of `joint` at vertex v (0 when it is not among the influences).
double WeightOf(const SkinWeights& w, int v, int joint) {
  double sum = 0;
  for (int k = 0; k < kMaxInfluences; ++k) {
    if (w.joints[v][k] == joint) sum += w.weights[v][k];
  }
  return sum;
}

void ExpectValidWeights(const SkinWeights& w, int num_vertices) {
  ASSERT_EQ(w.num_vertices(), num_vertices);
  EXPECT_LE(w.MaxWeightSumError(), 1e-5);
  for (int v = 0; v < num_vertices; ++v) {
    for (int k = 0; k < kMaxInfluences; ++k) ASSERT_GE(w.weights[v][k], 0.f) << "vertex " << v;
  }
}

// --- A closed capsule along a→b, tessellated in rings, optionally with UV seams: a longitude
// seam (the first column duplicated) and a duplicated ring at `seam_ring` (cylinder ring index,
// -1 = none), as a texture atlas would cut it. Welded by position afterwards.
struct CapsuleSpec {
  Vec3d a, b;
  double radius = 0.05;
  int segments = 24;          // around the axis
  int cylinder_rings = 66;    // rings from a to b, both included
  int cap_rings = 6;          // rings per hemisphere, pole excluded
  bool longitude_seam = true;
  int seam_ring = -1;
};

void AddCapsule(const CapsuleSpec& spec, Mesh* mesh) {
  const Vec3d axis = (spec.b - spec.a).normalized();
  const double length = (spec.b - spec.a).norm();
  const Vec3d e1 = axis.unitOrthogonal();
  const Vec3d e2 = axis.cross(e1);
  // Profile: (axial position from a, radius) per ring, bottom to top.
  std::vector<std::pair<double, double>> profile;
  for (int k = 1; k <= spec.cap_rings; ++k) {
    const double phi = 0.5 * M_PI * k / spec.cap_rings;
    profile.emplace_back(-spec.radius * std::cos(phi), spec.radius * std::sin(phi));
  }
  const int first_cylinder = static_cast<int>(profile.size()) - 1;  // the equator ring is t = 0
  for (int k = 1; k < spec.cylinder_rings; ++k)
    profile.emplace_back(length * k / (spec.cylinder_rings - 1), spec.radius);
  for (int k = spec.cap_rings - 1; k >= 1; --k) {
    const double phi = 0.5 * M_PI * k / spec.cap_rings;
    profile.emplace_back(length + spec.radius * std::cos(phi), spec.radius * std::sin(phi));
  }
  const int columns = spec.segments + (spec.longitude_seam ? 1 : 0);
  auto add_vertex = [&](const Vec3d& p, const Vec2f& uv) {
    mesh->positions.push_back(p.cast<float>());
    mesh->uvs.push_back(uv);
    return mesh->num_vertices() - 1;
  };
  // ring_lower[k] / ring_upper[k]: vertex ids of ring k as used by the faces below / above it.
  std::vector<std::vector<int>> ring_lower, ring_upper;
  for (size_t k = 0; k < profile.size(); ++k) {
    const auto [t, rho] = profile[k];
    auto make_ring = [&]() {
      std::vector<int> ids(spec.segments + 1);
      for (int s = 0; s < columns; ++s) {
        const double theta = 2 * M_PI * (s % spec.segments) / spec.segments;
        const Vec3d p = spec.a + t * axis + rho * (std::cos(theta) * e1 + std::sin(theta) * e2);
        ids[s] = add_vertex(p, Vec2f(float(s) / spec.segments, float(k) / profile.size()));
      }
      if (!spec.longitude_seam) ids[spec.segments] = ids[0];
      return ids;
    };
    ring_lower.push_back(make_ring());
    const bool seam = spec.seam_ring >= 0 && static_cast<int>(k) == first_cylinder + spec.seam_ring;
    ring_upper.push_back(seam ? make_ring() : ring_lower.back());
  }
  const int bottom = add_vertex(spec.a - spec.radius * axis, Vec2f(0.5f, 0.f));
  const int top = add_vertex(spec.b + spec.radius * axis, Vec2f(0.5f, 1.f));
  for (int s = 0; s < spec.segments; ++s) {
    mesh->faces.emplace_back(bottom, ring_lower[0][s + 1], ring_lower[0][s]);
    for (size_t k = 0; k + 1 < profile.size(); ++k) {
      const std::vector<int>& lo = ring_upper[k];
      const std::vector<int>& hi = ring_lower[k + 1];
      mesh->faces.emplace_back(lo[s], lo[s + 1], hi[s + 1]);
      mesh->faces.emplace_back(lo[s], hi[s + 1], hi[s]);
    }
    const std::vector<int>& last = ring_upper.back();
    mesh->faces.emplace_back(top, last[s], last[s + 1]);
  }
}

void FinishMesh(Mesh* mesh) {
  mesh->weld = WeldByPosition(mesh->positions, 1e-6f);
  mesh->normals = ComputeVertexNormals(mesh->positions, mesh->faces, mesh->weld);
  mesh->Validate();
}

// --- Arm: shoulder (0) → elbow (0.3) → wrist (0.55) → tip (0.65) along +X, radius 5 cm.
Skeleton ArmSkeleton() {
  Skeleton s;
  s.joint_names = {"shoulder", "elbow", "wrist", "tip"};
  s.parents = {-1, 0, 1, 2};
  s.rest_offsets = {Vec3d(0, 0, 0), Vec3d(0.3, 0, 0), Vec3d(0.25, 0, 0), Vec3d(0.1, 0, 0)};
  s.rest_rotations.assign(4, Quatd::Identity());
  return s;
}

Mesh ArmMesh(int seam_ring) {
  CapsuleSpec spec;
  spec.a = Vec3d(0, 0, 0);
  spec.b = Vec3d(0.65, 0, 0);
  spec.seam_ring = seam_ring;  // ring 30 is at x = 0.3, the elbow
  Mesh mesh;
  AddCapsule(spec, &mesh);
  FinishMesh(&mesh);
  return mesh;
}

TEST(BoneHeat, ArmWeightsAreLocalSmoothAndSumToOne) {
  const Mesh mesh = ArmMesh(/*seam_ring=*/30);
  const Skeleton skeleton = ArmSkeleton();
  BoneHeatSummary summary;
  const SkinWeights w = ComputeBoneHeatWeights(BoneHeatOptions(), mesh, skeleton, {}, &summary);
  ExpectValidWeights(w, mesh.num_vertices());
  EXPECT_EQ(summary.num_bones, 3);  // the tip is a leaf without a tail
  EXPECT_EQ(summary.num_no_visible_bone, 0);
  EXPECT_LT(summary.num_welded_vertices, summary.num_vertices);  // the seams were welded
  int mid_upper = 0, mid_fore = 0, near_elbow = 0, hand = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double x = mesh.positions[v].x();
    EXPECT_EQ(WeightOf(w, v, 3), 0.0) << "the leaf tip owns no bone";
    if (std::abs(x - 0.15) < 0.02) {  // middle of the upper arm
      ++mid_upper;
      EXPECT_GT(WeightOf(w, v, 0), 0.9) << "x = " << x;
    }
    if (std::abs(x - 0.425) < 0.02) {  // middle of the forearm
      ++mid_fore;
      EXPECT_GT(WeightOf(w, v, 1), 0.8) << "x = " << x;
    }
    if (std::abs(x - 0.3) < 0.012) {  // at the elbow: a blend, not a step
      ++near_elbow;
      EXPECT_GT(WeightOf(w, v, 0), 0.2) << "x = " << x;
      EXPECT_LT(WeightOf(w, v, 0), 0.8) << "x = " << x;
      EXPECT_GT(WeightOf(w, v, 1), 0.2) << "x = " << x;
      EXPECT_LT(WeightOf(w, v, 1), 0.8) << "x = " << x;
    }
    if (x > 0.58) {  // hand: nothing from the shoulder
      ++hand;
      EXPECT_LT(WeightOf(w, v, 0), 0.01) << "x = " << x;
      EXPECT_GT(WeightOf(w, v, 2), 0.5) << "x = " << x;
    }
  }
  EXPECT_GT(mid_upper, 0);
  EXPECT_GT(mid_fore, 0);
  EXPECT_GT(near_elbow, 0);
  EXPECT_GT(hand, 0);
}

TEST(BoneHeat, SeamAtTheElbowIsWeldedNotCut) {
  // A UV seam ring at the elbow: welded, the weights blend across it exactly as on the seamless
  // mesh; unwelded (identity weld map), the two halves decouple and the blend collapses.
  const Mesh seamed = ArmMesh(/*seam_ring=*/30);
  const Mesh seamless = ArmMesh(/*seam_ring=*/-1);
  const Skeleton skeleton = ArmSkeleton();
  const SkinWeights w_seamed = ComputeBoneHeatWeights(BoneHeatOptions(), seamed, skeleton, {});
  const SkinWeights w_seamless = ComputeBoneHeatWeights(BoneHeatOptions(), seamless, skeleton, {});
  std::unordered_map<int64_t, int> seamless_at;  // position on a 0.1 mm grid -> vertex
  auto key = [](const Vec3f& p) {
    auto cell = [](float x) { return int64_t{100000} + std::lround(x * 1e4); };
    return (cell(p.x()) * 200003 + cell(p.y())) * 200003 + cell(p.z());
  };
  for (int v = 0; v < seamless.num_vertices(); ++v) seamless_at[key(seamless.positions[v])] = v;
  double max_difference = 0;
  for (int v = 0; v < seamed.num_vertices(); ++v) {
    const auto it = seamless_at.find(key(seamed.positions[v]));
    ASSERT_NE(it, seamless_at.end());
    ASSERT_LT((seamless.positions[it->second] - seamed.positions[v]).norm(), 1e-6);
    for (int j = 0; j < 3; ++j)
      max_difference = std::max(
          max_difference, std::abs(WeightOf(w_seamed, v, j) - WeightOf(w_seamless, it->second, j)));
  }
  EXPECT_LT(max_difference, 1e-4);

  Mesh cut = seamed;
  for (int v = 0; v < cut.num_vertices(); ++v) cut.weld[v] = v;
  const SkinWeights w_cut = ComputeBoneHeatWeights(BoneHeatOptions(), cut, skeleton, {});
  double max_cut_difference = 0;
  for (int v = 0; v < seamed.num_vertices(); ++v) {
    if (std::abs(seamed.positions[v].x() - 0.3) < 1e-4)
      max_cut_difference =
          std::max(max_cut_difference, std::abs(WeightOf(w_cut, v, 0) - WeightOf(w_seamed, v, 0)));
  }
  EXPECT_GT(max_cut_difference, 0.2);
}

// --- A figure: torso, two legs, arms hanging beside the torso, shoulders, neck and head, as
// the zero level set of the union of capsule distances, polygonized by marching tetrahedra
// (one connected surface with realistic slivers and near-degenerate triangles).
struct Capsule {
  Vec3d a, b;
  double radius;
};

double CapsuleDistance(const Capsule& c, const Vec3d& p) {
  const Vec3d ab = c.b - c.a;
  const double t = std::clamp((p - c.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (c.a + t * ab - p).norm() - c.radius;
}

Mesh MarchingTetrahedra(const std::function<double(const Vec3d&)>& sdf, const AlignedBox3& box,
                        double h) {
  const Vec3i n = ((box.Size() / h).array().ceil().cast<int>() + 1).matrix();
  auto node = [&](int x, int y, int z) { return (int64_t(z) * n.y() + y) * n.x() + x; };
  auto node_position = [&](int64_t id) {
    const int x = id % n.x(), y = (id / n.x()) % n.y(), z = id / (int64_t(n.x()) * n.y());
    return Vec3d(box.min + h * Vec3d(x, y, z));
  };
  std::vector<double> f(int64_t(n.x()) * n.y() * n.z());
  for (int64_t id = 0; id < static_cast<int64_t>(f.size()); ++id) {
    f[id] = sdf(node_position(id));
    if (f[id] == 0) f[id] = 1e-12;
  }
  Mesh mesh;
  std::unordered_map<int64_t, int> edge_vertex;
  auto vertex_on_edge = [&](int64_t a, int64_t b) {
    if (a > b) std::swap(a, b);
    const int64_t key = a * int64_t(f.size()) + b;
    auto [it, inserted] = edge_vertex.emplace(key, mesh.num_vertices());
    if (inserted) {
      const double t = f[a] / (f[a] - f[b]);
      mesh.positions.push_back((node_position(a) + t * (node_position(b) - node_position(a))).cast<float>());
    }
    return it->second;
  };
  auto emit = [&](int q0, int q1, int q2, const Vec3d& outward) {
    const Vec3d p0 = mesh.positions[q0].cast<double>(), p1 = mesh.positions[q1].cast<double>(),
                p2 = mesh.positions[q2].cast<double>();
    if ((p1 - p0).cross(p2 - p0).dot(outward) < 0) std::swap(q1, q2);
    mesh.faces.emplace_back(q0, q1, q2);
  };
  // Six tetrahedra around the cube diagonal 0-6 (consistent across neighbouring cubes).
  static constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                                        {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  static constexpr int kTets[6][4] = {{0, 5, 1, 6}, {0, 1, 2, 6}, {0, 2, 3, 6},
                                      {0, 3, 7, 6}, {0, 7, 4, 6}, {0, 4, 5, 6}};
  for (int z = 0; z + 1 < n.z(); ++z)
    for (int y = 0; y + 1 < n.y(); ++y)
      for (int x = 0; x + 1 < n.x(); ++x) {
        int64_t corner[8];
        for (int c = 0; c < 8; ++c)
          corner[c] = node(x + kCorner[c][0], y + kCorner[c][1], z + kCorner[c][2]);
        for (const auto& tet : kTets) {
          int in[4], out[4], num_in = 0, num_out = 0;
          for (int k = 0; k < 4; ++k) {
            const int64_t id = corner[tet[k]];
            if (f[id] < 0) in[num_in++] = static_cast<int>(k);
            else out[num_out++] = static_cast<int>(k);
          }
          if (num_in == 0 || num_out == 0) continue;
          auto id = [&](int k) { return corner[tet[k]]; };
          Vec3d c_in = Vec3d::Zero(), c_out = Vec3d::Zero();
          for (int k = 0; k < num_in; ++k) c_in += node_position(id(in[k])) / num_in;
          for (int k = 0; k < num_out; ++k) c_out += node_position(id(out[k])) / num_out;
          const Vec3d outward = c_out - c_in;
          if (num_in == 1 || num_in == 3) {
            const int apex = num_in == 1 ? in[0] : out[0];
            const int* others = num_in == 1 ? out : in;
            emit(vertex_on_edge(id(apex), id(others[0])), vertex_on_edge(id(apex), id(others[1])),
                 vertex_on_edge(id(apex), id(others[2])), outward);
          } else {
            const int q0 = vertex_on_edge(id(in[0]), id(out[0]));
            const int q1 = vertex_on_edge(id(in[0]), id(out[1]));
            const int q2 = vertex_on_edge(id(in[1]), id(out[1]));
            const int q3 = vertex_on_edge(id(in[1]), id(out[0]));
            emit(q0, q1, q2, outward);
            emit(q0, q2, q3, outward);
          }
        }
      }
  mesh.uvs.assign(mesh.positions.size(), Vec2f::Zero());
  FinishMesh(&mesh);
  return mesh;
}

enum FigureJoint {
  kHips, kLHipJoint, kLeftUpLeg, kLeftLeg, kLeftFoot, kRHipJoint, kRightUpLeg, kRightLeg,
  kRightFoot, kSpine, kNeck, kLeftArm, kLeftForeArm, kLeftHand, kRightArm, kRightForeArm,
  kRightHand, kNumFigureJoints
};

Skeleton FigureSkeleton() {
  Skeleton s;
  s.joint_names = {"Hips",      "LHipJoint",  "LeftUpLeg",   "LeftLeg",  "LeftFoot",
                   "RHipJoint", "RightUpLeg", "RightLeg",    "RightFoot", "Spine",
                   "Neck",      "LeftArm",    "LeftForeArm", "LeftHand", "RightArm",
                   "RightForeArm", "RightHand"};
  s.parents = {-1, 0, 1, 2, 3, 0, 5, 6, 7, 0, 9, 9, 11, 12, 9, 14, 15};
  s.rest_offsets = {Vec3d(0, 1.0, 0),     Vec3d(0, 0, 0),      Vec3d(0.1, -0.05, 0),
                    Vec3d(0, -0.45, 0),   Vec3d(0, -0.43, 0),  Vec3d(0, 0, 0),
                    Vec3d(-0.1, -0.05, 0), Vec3d(0, -0.45, 0), Vec3d(0, -0.43, 0),
                    Vec3d(0, 0.25, 0),    Vec3d(0, 0.27, 0),   Vec3d(0.23, 0.25, 0),
                    Vec3d(0, -0.28, 0),   Vec3d(0, -0.24, 0),  Vec3d(-0.23, 0.25, 0),
                    Vec3d(0, -0.28, 0),   Vec3d(0, -0.24, 0)};
  s.rest_rotations.assign(s.joint_names.size(), Quatd::Identity());
  return s;
}

std::vector<Vec3d> FigureTails() {
  std::vector<Vec3d> tails(kNumFigureJoints, kNoTail);
  tails[kNeck] = Vec3d(0, 1.72, 0);
  tails[kLeftHand] = Vec3d(0.23, 0.88, 0);
  tails[kRightHand] = Vec3d(-0.23, 0.88, 0);
  return tails;
}

const Mesh& FigureMesh() {
  static const Mesh mesh = [] {
    std::vector<Capsule> parts = {
        {Vec3d(0, 0.92, 0), Vec3d(0, 1.45, 0), 0.14},       // torso
        {Vec3d(-0.23, 1.5, 0), Vec3d(0.23, 1.5, 0), 0.05},  // shoulders
        {Vec3d(0, 1.5, 0), Vec3d(0, 1.62, 0), 0.05},        // neck
        {Vec3d(0, 1.67, 0), Vec3d(0, 1.71, 0), 0.09},       // head
    };
    for (double side : {1.0, -1.0}) {
      parts.push_back({Vec3d(side * 0.1, 0.06, 0), Vec3d(side * 0.1, 0.98, 0), 0.06});   // leg
      parts.push_back({Vec3d(side * 0.23, 0.88, 0), Vec3d(side * 0.23, 1.5, 0), 0.045});  // arm
    }
    AlignedBox3 box;
    for (const Capsule& c : parts) {
      box.Extend(c.a.array() - c.radius - 0.03);
      box.Extend(c.b.array() + c.radius + 0.03);
      box.Extend(c.a.array() + c.radius + 0.03);
      box.Extend(c.b.array() - c.radius - 0.03);
    }
    return MarchingTetrahedra(
        [&](const Vec3d& p) {
          double d = 1e9;
          for (const Capsule& c : parts) d = std::min(d, CapsuleDistance(c, p));
          return d;
        },
        box, 0.0125);
  }();
  return mesh;
}

BoneHeatOptions FigureOptions() {
  BoneHeatOptions options;
  options.excluded_joints = {"LHipJoint", "RHipJoint"};
  return options;
}

TEST(BoneHeat, FigureWeightsAreLocal) {
  const Mesh& mesh = FigureMesh();
  const Skeleton skeleton = FigureSkeleton();
  BoneHeatSummary summary;
  const SkinWeights w =
      ComputeBoneHeatWeights(FigureOptions(), mesh, skeleton, FigureTails(), &summary);
  ExpectValidWeights(w, mesh.num_vertices());
  // Bones: Hips, Spine (3 segments), Neck, 2 × (UpLeg, Leg, Arm, ForeArm, Hand).
  EXPECT_EQ(summary.num_bones, 13);
  // Hips 3 (two points at its head: the excluded connectors' heads), Spine 3, Neck 1, legs 4,
  // arms 6.
  EXPECT_EQ(summary.num_segments, 3 + 3 + 1 + 4 + 6);
  EXPECT_LT(summary.num_no_visible_bone, mesh.num_vertices() / 100);
  RecordProperty("summary", summary.ToString());
  int foot = 0, inner = 0, forearm = 0, mid_shin = 0, mid_thigh = 0, knee = 0;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3f& p = mesh.positions[v];
    EXPECT_EQ(WeightOf(w, v, kLHipJoint), 0.0) << "excluded";
    EXPECT_EQ(WeightOf(w, v, kRHipJoint), 0.0) << "excluded";
    const bool left_leg = p.x() > 0.03 && p.x() < 0.17;
    // Inner side of the left leg, 8 cm from the right leg. (Up in the crotch, ~0.79 m, far from
    // every bone, both thighs' heat meets: the right thigh has ~0.3 there, ~0.01 at 0.62 m.)
    if (left_leg && p.x() < 0.05 && p.y() > 0.1 && p.y() < 0.55) {
      ++inner;
      for (int j : {kRightUpLeg, kRightLeg, kRightFoot})
        EXPECT_LT(WeightOf(w, v, j), 0.01) << "vertex " << v << " joint " << j << " at " << p.transpose();
    }
    if (left_leg && p.y() < 0.15) {  // near the end of the left leg
      ++foot;
      for (int j : {kRightUpLeg, kRightLeg, kRightFoot})
        EXPECT_LT(WeightOf(w, v, j), 0.01) << "vertex " << v << " joint " << j << " at " << p.transpose();
      EXPECT_GT(WeightOf(w, v, kLeftLeg), 0.9);
    }
    if (p.x() > 0.18 && p.y() > 1.07 && p.y() < 1.13) {  // middle of the left forearm
      ++forearm;
      EXPECT_LT(WeightOf(w, v, kLeftUpLeg), 0.01) << "vertex " << v;
      EXPECT_LT(WeightOf(w, v, kRightForeArm), 0.01) << "vertex " << v;
      EXPECT_GT(WeightOf(w, v, kLeftForeArm), 0.8) << "vertex " << v;
    }
    if (left_leg && std::abs(p.y() - 0.28) < 0.02) {
      ++mid_shin;
      EXPECT_EQ(w.DominantJoints()[v], kLeftLeg);
      EXPECT_GT(WeightOf(w, v, kLeftLeg), 0.9);
    }
    if (left_leg && std::abs(p.y() - 0.72) < 0.02) {
      ++mid_thigh;  // the top of the thigh merges into the pelvis: the hips take a little more
      EXPECT_EQ(w.DominantJoints()[v], kLeftUpLeg);
      EXPECT_GT(WeightOf(w, v, kLeftUpLeg), 0.8);
    }
    if (left_leg && std::abs(p.y() - 0.5) < 0.008) {  // knee: a blend
      ++knee;
      EXPECT_GT(WeightOf(w, v, kLeftUpLeg), 0.2) << "vertex " << v;
      EXPECT_LT(WeightOf(w, v, kLeftUpLeg), 0.8) << "vertex " << v;
      EXPECT_GT(WeightOf(w, v, kLeftLeg), 0.2) << "vertex " << v;
      EXPECT_LT(WeightOf(w, v, kLeftLeg), 0.8) << "vertex " << v;
    }
  }
  EXPECT_GT(foot, 10);
  EXPECT_GT(inner, 10);
  EXPECT_GT(forearm, 10);
  EXPECT_GT(mid_shin, 10);
  EXPECT_GT(mid_thigh, 10);
  EXPECT_GT(knee, 5);
}

TEST(BoneHeat, OccludedNearestBoneDoesNotAttract) {
  // The torso's side next to the hanging arm is 9 cm from the arm bone and 14 cm from the spine,
  // but the arm's own surface hides the arm bone: the visibility test must keep the arm's weight
  // off the torso. Without it, the torso patch facing the arm (|angle| < 35 degrees) is labelled
  // with the arm, and heat gives these vertices about a third of their weight from the arm
  // (measured 0.32-0.37; a 1-D estimate across the patch gives ~0.5), so the case is a real one.
  const Mesh& mesh = FigureMesh();
  const Skeleton skeleton = FigureSkeleton();
  BoneHeatOptions options = FigureOptions();
  const SkinWeights with = ComputeBoneHeatWeights(options, mesh, skeleton, FigureTails());
  options.test_visibility = false;
  const SkinWeights without = ComputeBoneHeatWeights(options, mesh, skeleton, FigureTails());
  int side = 0;
  double max_with = 0, min_without = 1;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Vec3f& p = mesh.positions[v];
    if (!(p.x() > 0.125 && p.x() < 0.16 && std::abs(p.z()) < 0.03 && p.y() > 1.12 &&
          p.y() < 1.2))
      continue;
    ++side;
    const double arm_with = WeightOf(with, v, kLeftArm) + WeightOf(with, v, kLeftForeArm) +
                            WeightOf(with, v, kLeftHand);
    const double arm_without = WeightOf(without, v, kLeftArm) +
                               WeightOf(without, v, kLeftForeArm) +
                               WeightOf(without, v, kLeftHand);
    EXPECT_LT(arm_with, 0.01) << "vertex " << v << " at y = " << p.y();
    max_with = std::max(max_with, arm_with);
    min_without = std::min(min_without, arm_without);
    EXPECT_GT(arm_without, 0.2) << "vertex " << v << " at y = " << p.y();
    const int dominant = with.DominantJoints()[v];
    EXPECT_TRUE(dominant == kHips || dominant == kSpine) << "dominant " << dominant;
  }
  EXPECT_GT(side, 3);
  RecordProperty("max_arm_weight_with_visibility", std::to_string(max_with));
  RecordProperty("min_arm_weight_without_visibility", std::to_string(min_without));
}

TEST(BoneHeat, SameWeightsOnOneThreadAndMany) {
  const Mesh mesh = ArmMesh(30);
  const Skeleton skeleton = ArmSkeleton();
  SkinWeights one;
  {
    ThreadLimit limit(1);
    one = ComputeBoneHeatWeights(BoneHeatOptions(), mesh, skeleton, {});
  }
  const SkinWeights many = ComputeBoneHeatWeights(BoneHeatOptions(), mesh, skeleton, {});
  EXPECT_EQ(one.joints, many.joints);
  EXPECT_EQ(one.weights, many.weights);
}

TEST(BoneHeat, SegmentsFollowChildrenTailsLeavesAndExclusions) {
  const Skeleton arm = ArmSkeleton();
  BoneHeatOptions options;
  std::vector<HeatBoneSegment> segments = HeatBoneSegments(options, arm, {});
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_TRUE(segments[1].head_in_world.isApprox(Vec3d(0.3, 0, 0)));
  EXPECT_TRUE(segments[1].tail_in_world.isApprox(Vec3d(0.55, 0, 0)));
  // A leaf bone continues the parent's direction.
  options.leaf_bone_length = 0.1;
  segments = HeatBoneSegments(options, arm, {});
  ASSERT_EQ(segments.size(), 4u);
  EXPECT_EQ(segments[3].joint, 3);
  EXPECT_TRUE(segments[3].tail_in_world.isApprox(Vec3d(0.75, 0, 0)));
  // A tail replaces the segments to the children; exclusion removes a joint's bones.
  std::vector<Vec3d> tails(4, kNoTail);
  tails[0] = Vec3d(0, 0.2, 0);
  options.leaf_bone_length = 0;
  options.excluded_joints = {"wrist"};
  segments = HeatBoneSegments(options, arm, tails);
  ASSERT_EQ(segments.size(), 2u);
  EXPECT_TRUE(segments[0].tail_in_world.isApprox(Vec3d(0, 0.2, 0)));
  EXPECT_EQ(segments[1].joint, 1);
  // Figure without tails or exclusions: Hips 3, the two hip connectors 2, legs 4, Spine 3, arms
  // 4 (hands and neck are leaves).
  EXPECT_EQ(HeatBoneSegments(BoneHeatOptions(), FigureSkeleton(), {}).size(), 3u + 2 + 4 + 3 + 4);
}

TEST(BoneHeat, BadInputThrowsInputError) {
  const Skeleton skeleton = ArmSkeleton();
  const Mesh good = ArmMesh(-1);
  const BoneHeatOptions options;
  Mesh empty;
  EXPECT_THROW(ComputeBoneHeatWeights(options, empty, skeleton, {}), InputError);
  Mesh no_faces = good;
  no_faces.faces.clear();
  EXPECT_THROW(ComputeBoneHeatWeights(options, no_faces, skeleton, {}), InputError);
  Mesh nan = good;
  nan.positions[7].y() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(ComputeBoneHeatWeights(options, nan, skeleton, {}), InputError);
  EXPECT_THROW(ComputeBoneHeatWeights(options, good, skeleton, {Vec3d::Zero()}), InputError);
  BoneHeatOptions unknown;
  unknown.excluded_joints = {"knee"};
  EXPECT_THROW(ComputeBoneHeatWeights(unknown, good, skeleton, {}), InputError);
  BoneHeatOptions all_excluded;
  all_excluded.excluded_joints = {"shoulder", "elbow", "wrist"};
  EXPECT_THROW(ComputeBoneHeatWeights(all_excluded, good, skeleton, {}), InputError);
  BoneHeatOptions bad;
  bad.heat_constant = -1;
  EXPECT_THROW(bad.Check(), InputError);
  bad = BoneHeatOptions();
  bad.min_weight = 0.7;
  EXPECT_THROW(bad.Check(), InputError);
  try {
    bad.Check();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_weight"), std::string::npos);
  }
}

}  // namespace
}  // namespace vbc
