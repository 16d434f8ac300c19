// Linear blend skinning (positions and normals) of a seeded synthetic 15k-vertex mesh with four
// influences per vertex over a 31-joint skeleton in a random pose. Target (issue): <= 0.3 ms
// single-threaded.
//   skinning_bench --benchmark_filter=SkinMesh/threads:1   single-threaded figure
#include <benchmark/benchmark.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <random>
#include <string>
#include <vector>

#include "vbc/body/skinning.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

constexpr int kVertices = 15000;
constexpr int kJoints = 31;

struct SkinningScene {
  Skeleton skeleton;
  Pose pose;
  std::vector<Vec3f> positions, normals;
  SkinWeights weights;
};

// A random tree of kJoints joints (each joint's parent among the earlier ones), random rest
// offsets and rotations, a random pose, and vertices with four distinct random influences.
SkinningScene MakeScene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_rotation = [&](double max_angle) {
    return Quatd(Eigen::AngleAxisd(max_angle * u(rng), Vec3d(u(rng), u(rng), u(rng)).normalized()));
  };
  SkinningScene s;
  for (int j = 0; j < kJoints; ++j) {
    s.skeleton.joint_names.push_back("joint" + std::to_string(j));
    s.skeleton.parents.push_back(j == 0 ? -1 : std::uniform_int_distribution<int>(std::max(0, j - 4), j - 1)(rng));
    s.skeleton.rest_offsets.push_back(j == 0 ? Vec3d(0, 0.9, 0) : Vec3d(0.2 * Vec3d(u(rng), u(rng), u(rng))));
    s.skeleton.rest_rotations.push_back(random_rotation(0.5));
  }
  s.skeleton.Validate();
  s.pose = RestPose(s.skeleton);
  for (Quatd& q : s.pose.rotations) q = random_rotation(1.0);
  s.pose.root_translation = Vec3d(0.3, 0.95, -0.2);

  std::uniform_int_distribution<int> joint(0, kJoints - 1);
  std::uniform_real_distribution<float> w(0.05f, 1.f);
  for (int v = 0; v < kVertices; ++v) {
    s.positions.push_back(Vec3f(u(rng), 0.9 + u(rng), 0.2 * u(rng)));
    s.normals.push_back(Vec3f(u(rng), u(rng), u(rng)).normalized());
    std::array<int, kMaxInfluences> j{};
    std::array<float, kMaxInfluences> wt{};
    float sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      do {
        j[k] = joint(rng);
      } while (std::find(j.begin(), j.begin() + k, j[k]) != j.begin() + k);
      wt[k] = w(rng);
      sum += wt[k];
    }
    for (float& x : wt) x /= sum;
    s.weights.joints.push_back(j);
    s.weights.weights.push_back(wt);
  }
  return s;
}

const SkinningScene& Scene() {
  static const SkinningScene scene = MakeScene(20110807);
  return scene;
}

// range(0): TBB threads (0 = all cores).
void BM_SkinMesh(benchmark::State& state) {
  const ThreadLimit limit(static_cast<int>(state.range(0)));
  const SkinningScene& s = Scene();
  const std::vector<Affine3f> transforms = SkinningTransforms(s.skeleton, s.pose);
  std::vector<Vec3f> positions, normals;
  for (auto _ : state) {
    SkinMesh(s.positions, s.normals, s.weights, transforms, &positions, &normals);
    benchmark::DoNotOptimize(positions.data());
    benchmark::DoNotOptimize(normals.data());
  }
  state.counters["vertices"] = kVertices;
  state.counters["joints"] = kJoints;
  state.counters["vertices/s"] =
      benchmark::Counter(static_cast<double>(kVertices), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SkinMesh)->ArgName("threads")->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The plain reference (single-threaded by construction), for scale.
void BM_SkinMeshReference(benchmark::State& state) {
  const SkinningScene& s = Scene();
  const std::vector<Affine3f> transforms = SkinningTransforms(s.skeleton, s.pose);
  std::vector<Vec3f> positions, normals;
  for (auto _ : state) {
    SkinMeshReference(s.positions, s.normals, s.weights, transforms, &positions, &normals);
    benchmark::DoNotOptimize(positions.data());
  }
}
BENCHMARK(BM_SkinMeshReference)->Unit(benchmark::kMicrosecond);

// Forward kinematics and skinning matrices of the 31-joint skeleton alone.
void BM_SkinningTransforms(benchmark::State& state) {
  const SkinningScene& s = Scene();
  for (auto _ : state) {
    std::vector<Affine3f> transforms = SkinningTransforms(s.skeleton, s.pose);
    benchmark::DoNotOptimize(transforms.data());
  }
}
BENCHMARK(BM_SkinningTransforms)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace vbc

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::err);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
