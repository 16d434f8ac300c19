// Bone-heat skin weights on a procedural mannequin: a 31-joint CMU-style skeleton (29 bones once
// the hip connectors are excluded and the leaves own 4 cm bones) and ~15k vertices of
// overlapping closed capsules, one per body segment (vertices inside another capsule see no
// bone and fall back to the nearest one: counter no_visible). Target (issue): <= 10 s.
//   bone_heat_bench --benchmark_filter=BoneHeat/threads:1   single-threaded figure
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "vbc/body/bone_heat.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

// Closed capsule a→b of `radius`, about `spacing` metres between rings and around the axis.
void AddCapsule(const Vec3d& a, const Vec3d& b, double radius, double spacing, Mesh* mesh) {
  const Vec3d axis = (b - a).normalized();
  const double length = (b - a).norm();
  const Vec3d e1 = axis.unitOrthogonal();
  const Vec3d e2 = axis.cross(e1);
  const int segments = std::max(8, static_cast<int>(std::ceil(2 * M_PI * radius / spacing)));
  const int cap_rings = std::max(3, static_cast<int>(std::ceil(0.5 * M_PI * radius / spacing)));
  const int cylinder_rings = std::max(2, static_cast<int>(std::ceil(length / spacing)) + 1);
  std::vector<std::pair<double, double>> profile;  // (axial position, radius) per ring
  for (int k = 1; k <= cap_rings; ++k) {
    const double phi = 0.5 * M_PI * k / cap_rings;
    profile.emplace_back(-radius * std::cos(phi), radius * std::sin(phi));
  }
  for (int k = 1; k < cylinder_rings; ++k)
    profile.emplace_back(length * k / (cylinder_rings - 1), radius);
  for (int k = cap_rings - 1; k >= 1; --k) {
    const double phi = 0.5 * M_PI * k / cap_rings;
    profile.emplace_back(length + radius * std::cos(phi), radius * std::sin(phi));
  }
  const int base = mesh->num_vertices();
  for (const auto& [t, rho] : profile) {
    for (int s = 0; s < segments; ++s) {
      const double theta = 2 * M_PI * s / segments;
      mesh->positions.push_back(
          (a + t * axis + rho * (std::cos(theta) * e1 + std::sin(theta) * e2)).cast<float>());
    }
  }
  const int bottom = mesh->num_vertices();
  mesh->positions.push_back((a - radius * axis).cast<float>());
  const int top = mesh->num_vertices();
  mesh->positions.push_back((b + radius * axis).cast<float>());
  auto id = [&](size_t ring, int s) { return base + static_cast<int>(ring) * segments + s % segments; };
  for (int s = 0; s < segments; ++s) {
    mesh->faces.emplace_back(bottom, id(0, s + 1), id(0, s));
    for (size_t k = 0; k + 1 < profile.size(); ++k) {
      mesh->faces.emplace_back(id(k, s), id(k, s + 1), id(k + 1, s + 1));
      mesh->faces.emplace_back(id(k, s), id(k + 1, s + 1), id(k + 1, s));
    }
    mesh->faces.emplace_back(top, id(profile.size() - 1, s), id(profile.size() - 1, s + 1));
  }
}

struct Mannequin {
  Mesh mesh;
  Skeleton skeleton;
  std::vector<Vec3d> tails;
};

Mannequin MakeMannequin(double spacing) {
  Mannequin m;
  // Joint world positions at rest (T-pose), parents first.
  struct J {
    std::string name;
    std::string parent;
    Vec3d p;
  };
  std::vector<J> joints = {{"Hips", "", {0, 0.95, 0}},
                           {"LowerBack", "Hips", {0, 1.0, 0}},
                           {"Spine", "LowerBack", {0, 1.12, 0}},
                           {"Spine1", "Spine", {0, 1.25, 0}},
                           {"Neck", "Spine1", {0, 1.42, 0}},
                           {"Neck1", "Neck", {0, 1.5, 0}},
                           {"Head", "Neck1", {0, 1.58, 0}}};
  for (const char* side : {"Left", "Right"}) {
    const double sx = std::string(side) == "Left" ? 1 : -1;
    const std::string L = side, H = sx > 0 ? "L" : "R";
    joints.push_back({H + "HipJoint", "Hips", {0, 0.95, 0}});
    joints.push_back({L + "UpLeg", H + "HipJoint", {sx * 0.09, 0.88, 0}});
    joints.push_back({L + "Leg", L + "UpLeg", {sx * 0.09, 0.48, 0}});
    joints.push_back({L + "Foot", L + "Leg", {sx * 0.09, 0.08, 0}});
    joints.push_back({L + "ToeBase", L + "Foot", {sx * 0.09, 0.03, 0.12}});
    joints.push_back({L + "Shoulder", "Spine1", {sx * 0.03, 1.38, 0}});
    joints.push_back({L + "Arm", L + "Shoulder", {sx * 0.18, 1.4, 0}});
    joints.push_back({L + "ForeArm", L + "Arm", {sx * 0.46, 1.4, 0}});
    joints.push_back({L + "Hand", L + "ForeArm", {sx * 0.72, 1.4, 0}});
    joints.push_back({L + "FingerBase", L + "Hand", {sx * 0.8, 1.4, 0}});
    joints.push_back({L + "HandIndex1", L + "FingerBase", {sx * 0.86, 1.4, 0}});
    joints.push_back({H + "Thumb", L + "Hand", {sx * 0.75, 1.4, 0.04}});
  }
  Skeleton& s = m.skeleton;
  for (const J& j : joints) {
    const int parent = j.parent.empty() ? -1 : s.FindJoint(j.parent);
    s.joint_names.push_back(j.name);
    s.parents.push_back(parent);
    s.rest_offsets.push_back(parent < 0 ? j.p : Vec3d(j.p - joints[parent].p));
    s.rest_rotations.push_back(Quatd::Identity());
  }
  m.tails.assign(joints.size(), Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  m.tails[s.FindJoint("Head")] = Vec3d(0, 1.78, 0);

  struct C {
    Vec3d a, b;
    double r;
  };
  std::vector<C> parts = {{{-0.09, 0.92, 0}, {0.09, 0.92, 0}, 0.11},   // pelvis
                          {{0, 0.95, 0}, {0, 1.3, 0}, 0.14},           // abdomen
                          {{-0.12, 1.33, 0}, {0.12, 1.33, 0}, 0.1},    // chest
                          {{0, 1.4, 0}, {0, 1.52, 0}, 0.05},           // neck
                          {{0, 1.62, 0}, {0, 1.7, 0}, 0.1}};           // head
  for (double sx : {1.0, -1.0}) {
    parts.push_back({{sx * 0.09, 0.88, 0}, {sx * 0.09, 0.48, 0}, 0.07});          // thigh
    parts.push_back({{sx * 0.09, 0.48, 0}, {sx * 0.09, 0.08, 0}, 0.05});          // shin
    parts.push_back({{sx * 0.09, 0.05, -0.03}, {sx * 0.09, 0.04, 0.14}, 0.04});   // foot
    parts.push_back({{sx * 0.18, 1.4, 0}, {sx * 0.46, 1.4, 0}, 0.045});           // upper arm
    parts.push_back({{sx * 0.46, 1.4, 0}, {sx * 0.72, 1.4, 0}, 0.04});            // forearm
    parts.push_back({{sx * 0.72, 1.4, 0}, {sx * 0.86, 1.4, 0}, 0.03});            // hand
    parts.push_back({{sx * 0.74, 1.4, 0.02}, {sx * 0.78, 1.4, 0.06}, 0.012});     // thumb
  }
  for (const C& c : parts) AddCapsule(c.a, c.b, c.r, spacing, &m.mesh);
  m.mesh.uvs.assign(m.mesh.positions.size(), Vec2f::Zero());
  m.mesh.weld = WeldByPosition(m.mesh.positions, 1e-7f);
  m.mesh.normals = ComputeVertexNormals(m.mesh.positions, m.mesh.faces, m.mesh.weld);
  return m;
}

BoneHeatOptions MannequinOptions() {
  BoneHeatOptions options;
  options.excluded_joints = {"LHipJoint", "RHipJoint"};
  options.leaf_bone_length = 0.04;
  return options;
}

// range(0): TBB threads (0 = all cores).
void BM_BoneHeat(benchmark::State& state) {
  const ThreadLimit limit(static_cast<int>(state.range(0)));
  static const Mannequin mannequin = MakeMannequin(0.0145);
  BoneHeatSummary summary;
  for (auto _ : state) {
    SkinWeights weights = ComputeBoneHeatWeights(MannequinOptions(), mannequin.mesh,
                                                 mannequin.skeleton, mannequin.tails, &summary);
    benchmark::DoNotOptimize(weights.weights.data());
  }
  state.counters["vertices"] = summary.num_vertices;
  state.counters["bones"] = summary.num_bones;
  state.counters["no_visible"] = summary.num_no_visible_bone;
  state.counters["visibility_ms"] = summary.visibility_ms;
  state.counters["factor_ms"] = summary.factorization_ms;
  state.counters["solve_ms"] = summary.solve_ms;
}
BENCHMARK(BM_BoneHeat)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

}  // namespace
}  // namespace vbc

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::err);  // the per-run summary is in the counters
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
