// Raster stage: a ~30k-triangle, 1.7 m procedural body seen from 3 m by a 1296 x 972 camera, the
// body filling most of the image height. Single-threaded (the target: depth + face id + label in
// <= 10 ms per call on one thread).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <optional>

#include "vbc/raster/procedural_mesh.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/raster/visibility.h"

namespace vbc {
namespace {

struct Scene {
  LabeledMesh body = MakeProceduralBody();
  Camera camera = LookAtCamera("bench", Vec3d(0.6, 1.0, 2.95), Vec3d(0, 0.88, 0), Vec3d(0, 1, 0),
                               36, 1296, 972);
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

void RunRasterize(benchmark::State& state, RasterOptions options, bool reference = false) {
  // One thread unless the benchmark measures the parallel variant.
  std::optional<tbb::global_control> single_thread;
  if (!options.parallel) single_thread.emplace(tbb::global_control::max_allowed_parallelism, 1);
  const Scene& scene = GetScene();
  RasterBuffers buffers;
  int64_t covered = 0;
  for (auto _ : state) {
    if (reference) {
      RasterizeReference(options, scene.camera, scene.body.positions, scene.body.faces,
                         scene.body.face_labels, &buffers);
    } else {
      Rasterize(options, scene.camera, scene.body.positions, scene.body.faces,
                scene.body.face_labels, &buffers);
    }
    benchmark::DoNotOptimize(buffers.face_id.data());
  }
  for (int32_t f : buffers.face_id) covered += f >= 0;
  state.counters["triangles"] = static_cast<double>(scene.body.faces.size());
  state.counters["covered_px"] = static_cast<double>(covered);
}

RasterOptions DepthFaceLabel() {
  RasterOptions options;
  options.compute_labels = true;
  options.compute_coverage = false;
  return options;
}

void BM_RasterizeDepthFaceLabel(benchmark::State& state) { RunRasterize(state, DepthFaceLabel()); }

void BM_RasterizeDepthFaceLabelCulled(benchmark::State& state) {
  RasterOptions options = DepthFaceLabel();
  options.cull_back_faces = true;
  RunRasterize(state, options);
}

void BM_RasterizeWithBarycentrics(benchmark::State& state) {
  RasterOptions options = DepthFaceLabel();
  options.compute_barycentrics = true;
  options.compute_coverage = true;
  RunRasterize(state, options);
}

void BM_RasterizeSupersample2(benchmark::State& state) {
  RasterOptions options = DepthFaceLabel();
  options.supersample = 2;
  options.compute_coverage = true;
  RunRasterize(state, options);
}

void BM_RasterizeDepthFaceLabelParallel(benchmark::State& state) {
  RasterOptions options = DepthFaceLabel();
  options.parallel = true;
  RunRasterize(state, options);
}

void BM_RasterizeReference(benchmark::State& state) {
  RunRasterize(state, DepthFaceLabel(), /*reference=*/true);
}

// Visibility bitset from a rendered view and V between two views.
void BM_VisibleFacetsAndCountCommon(benchmark::State& state) {
  tbb::global_control single_thread(tbb::global_control::max_allowed_parallelism, 1);
  const Scene& scene = GetScene();
  const int num_facets = static_cast<int>(scene.body.faces.size());
  RasterBuffers buffers;
  Rasterize(DepthFaceLabel(), scene.camera, scene.body.positions, scene.body.faces,
            scene.body.face_labels, &buffers);
  FacetBitset other(num_facets);
  for (int f = 0; f < num_facets; f += 2) other.Set(f);
  FacetBitset visible;
  for (auto _ : state) {
    ComputeVisibleFacets(VisibilityOptions(), buffers, num_facets, &visible);
    benchmark::DoNotOptimize(CountCommon(visible, other));
  }
}

BENCHMARK(BM_RasterizeDepthFaceLabel)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RasterizeDepthFaceLabelCulled)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RasterizeWithBarycentrics)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RasterizeSupersample2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RasterizeDepthFaceLabelParallel)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RasterizeReference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VisibleFacetsAndCountCommon)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
