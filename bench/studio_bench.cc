// Studio stage: one studio view (pose, fold state, key-light shadow map, 2 x 2 supersampled
// raster, shading, backdrop, response, noise) of the sample actor, single-threaded. Target: a
// 640 x 480 view in <= 30 ms on one thread. The sample actor is built from
// /usr/share/assimp/models/Collada/human.zae when installed; otherwise the benchmark reports an
// error (the procedural raster body has no skeleton or UVs to shade).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/studio/appearance.h"
#include "vbc/studio/rig.h"

namespace vbc {
namespace {

const Actor* BenchActor() {
  static const std::unique_ptr<Actor> actor = []() -> std::unique_ptr<Actor> {
    const SampleActorOptions options;
    if (!std::filesystem::exists(options.mesh_file)) return nullptr;
    return std::make_unique<Actor>(BuildSampleActor(options, nullptr));
  }();
  return actor.get();
}

// A pose with bent elbows and knees (folds and creases active) seen by the first rig camera.
void RunStudioView(benchmark::State& state, RigPreset preset, bool single_thread) {
  const Actor* actor = BenchActor();
  if (actor == nullptr) {
    state.SkipWithError("sample actor mesh absent (/usr/share/assimp/models/Collada/human.zae)");
    return;
  }
  std::unique_ptr<tbb::global_control> limit;
  if (single_thread) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
  const StudioRenderer renderer(StudioOptions(), *actor);
  Pose pose = RestPose(actor->skeleton);
  for (const char* name : {"LeftForeArm", "RightForeArm", "LeftLeg", "RightLeg"}) {
    const int j = actor->skeleton.FindJoint(name);
    if (j >= 0) pose.rotations[j] = Quatd(Eigen::AngleAxisd(0.9, Vec3d::UnitX()));
  }
  const Camera camera = MakeRig(preset)[1];
  const CameraResponse response = MakeCameraResponse(renderer.options(), 1);
  uint64_t key = 0;
  int64_t actor_pixels = 0;
  for (auto _ : state) {
    const StudioView view = renderer.Render(pose, camera, response, ++key);
    benchmark::DoNotOptimize(view.image.data);
    actor_pixels = cv::countNonZero(view.mask);
  }
  state.counters["actor_px"] = static_cast<double>(actor_pixels);
  state.counters["width"] = camera.width;
}

void BM_RenderStudioView640(benchmark::State& state) { RunStudioView(state, RigPreset::kSmall8, true); }
void BM_RenderStudioView1296(benchmark::State& state) { RunStudioView(state, RigPreset::kPaper12, true); }
void BM_RenderStudioView640Parallel(benchmark::State& state) { RunStudioView(state, RigPreset::kSmall8, false); }

BENCHMARK(BM_RenderStudioView640)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStudioView1296)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderStudioView640Parallel)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
