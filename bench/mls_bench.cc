// MLS backward map (synthesis, DESIGN.md §5): one body part of a 640x480 target, an elliptic
// domain 400 px tall and 200 px wide, 60 constraints inside it with a smooth bend, rigid MLS,
// grid step 8. The grid path on 1 and 2 threads, the per-pixel reference on 1 thread, and the grid
// path with an `exact` band where the part meets its neighbour, and plain bilinear without the
// refinement near constraints (MlsOptions::max_interpolation_error = infinity). Synthesis runs ~16 parts x a few
// source views per frame in < ~100 ms on 2 threads, so one map must stay well under 1 ms.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>
#include <random>

#include "vbc/synthesis/mls.h"

namespace vbc {
namespace {

struct Scene {
  cv::Size size{640, 480};
  cv::Mat domain, exact;
  std::vector<Vec2d> p, q;

  Scene() {
    domain = cv::Mat::zeros(size, CV_8UC1);
    cv::ellipse(domain, cv::Point(320, 240), cv::Size(100, 200), 0, 0, 360, cv::Scalar(255), -1);
    // A 9 px band across the part, as where an upper arm meets the forearm.
    exact = cv::Mat::zeros(size, CV_8UC1);
    cv::line(exact, cv::Point(200, 300), cv::Point(440, 330), cv::Scalar(1), 9);
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> ux(220, 420), uy(40, 440);
    while (p.size() < 60) {
      const Vec2d x(ux(rng), uy(rng));
      if (!domain.at<uint8_t>(static_cast<int>(x.y()), static_cast<int>(x.x()))) continue;
      p.push_back(x);
      // Bend about the part's centre: rotation growing with height, plus a drift.
      const double angle = 0.3 * (x.y() - 240) / 200;
      q.push_back(Eigen::Rotation2Dd(angle) * (x - Vec2d(320, 240)) + Vec2d(330, 235));
    }
  }
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

MlsOptions RigidGrid8() {
  MlsOptions options;
  options.kind = MlsKind::kRigid;
  options.grid_step = 8;
  return options;
}

void Report(benchmark::State& state, const MlsMapStats& stats) {
  state.counters["domain_px"] = static_cast<double>(stats.domain_pixels);
  state.counters["exact_px"] = static_cast<double>(stats.exact_pixels);
  state.counters["grid_nodes"] = static_cast<double>(stats.grid_nodes);
  state.counters["refine_evals"] = static_cast<double>(stats.refinement_evaluations);
}

void RunGrid(benchmark::State& state, bool with_exact, bool refine = true) {
  const int threads = static_cast<int>(state.range(0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  const Scene& scene = GetScene();
  MlsOptions options = RigidGrid8();
  if (!refine) options.max_interpolation_error = std::numeric_limits<double>::infinity();
  const MlsDeformer deformer(options, scene.p, scene.q);
  cv::Mat map;
  MlsMapStats stats;
  for (auto _ : state) {
    MlsBackwardMap(deformer, scene.size, scene.domain, with_exact ? scene.exact : cv::Mat(), &map,
                   &stats);
    benchmark::DoNotOptimize(map.data);
  }
  Report(state, stats);
}

void BM_MlsGrid(benchmark::State& state) { RunGrid(state, false); }
void BM_MlsGridWithExactBand(benchmark::State& state) { RunGrid(state, true); }
void BM_MlsGridNoRefinement(benchmark::State& state) { RunGrid(state, false, false); }

void BM_MlsReference(benchmark::State& state) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  const Scene& scene = GetScene();
  const MlsDeformer deformer(RigidGrid8(), scene.p, scene.q);
  cv::Mat map;
  for (auto _ : state) {
    MlsBackwardMapReference(deformer, scene.size, scene.domain, &map);
    benchmark::DoNotOptimize(map.data);
  }
  state.counters["domain_px"] = cv::countNonZero(scene.domain);
}

// One exact evaluation, for the per-point cost with 60 constraints, by kind.
void BM_MlsMapPoint(benchmark::State& state) {
  const Scene& scene = GetScene();
  MlsOptions options = RigidGrid8();
  options.kind = static_cast<MlsKind>(state.range(0));
  const MlsDeformer deformer(options, scene.p, scene.q);
  Vec2d v(301.5, 222.25);
  for (auto _ : state) {
    benchmark::DoNotOptimize(v = deformer.Map(v) * 0.5 + Vec2d(160.7, 120.1));
  }
  state.SetLabel(ToString(options.kind));
}

BENCHMARK(BM_MlsGrid)->Arg(1)->Arg(2)->ArgName("threads")->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MlsGridWithExactBand)->Arg(1)->Arg(2)->ArgName("threads")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MlsGridNoRefinement)->Arg(1)->Arg(2)->ArgName("threads")
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MlsReference)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MlsMapPoint)
    ->Arg(static_cast<int>(MlsKind::kAffine))
    ->Arg(static_cast<int>(MlsKind::kSimilarity))
    ->Arg(static_cast<int>(MlsKind::kRigid))
    ->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
