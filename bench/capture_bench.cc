// Studio capture throughput (images per second): the sample actor performing a built-in walk,
// filmed by the small8 and paper12 rigs into a fresh database (render + visibility + PNG + SQLite).
// Default threads (capture parallelizes over the cameras of a frame).
#include <benchmark/benchmark.h>

#include <filesystem>

#include "vbc/actor/sample_actor.h"
#include "vbc/pipeline/capture.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

const Actor* SampleActor() {
  static const Actor* actor = [] {
    if (!fs::exists(SampleActorOptions{}.mesh_file)) return static_cast<Actor*>(nullptr);
    return new Actor(BuildSampleActor(SampleActorOptions{}, nullptr));
  }();
  return actor;
}

void BM_Capture(benchmark::State& state, const char* rig) {
  const Actor* actor = SampleActor();
  if (actor == nullptr) {
    state.SkipWithError("human.zae absent (install assimp-testmodels)");
    return;
  }
  CaptureOptions options;
  options.rig = rig;
  options.motions = {"builtin:walk"};
  options.frames = "4";
  options.quiet = true;
  const fs::path folder = fs::temp_directory_path() / (std::string("vbc_capture_bench_") + rig);
  int64_t images = 0;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(folder);
    state.ResumeTiming();
    images += CaptureDatabase(options, *actor, folder).images_written;
  }
  state.SetItemsProcessed(images);
  fs::remove_all(folder);
}
BENCHMARK_CAPTURE(BM_Capture, small8, "small8")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
BENCHMARK_CAPTURE(BM_Capture, paper12, "paper12")->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
