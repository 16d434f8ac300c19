// ꟻLIP (eval, flip.h) on a 640x480 frame, one thread: the whole image, and the region mean on an
// actor-sized region (what `vbc eval` computes per frame and mode: the bounding box of the
// region grown by the filters' reach). The test image is a blurred, shifted copy of a textured
// reference, so that both the colour and the feature pipelines see differences.
#include <benchmark/benchmark.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <random>

#include "vbc/eval/detail.h"
#include "vbc/eval/flip.h"

namespace vbc {
namespace {

struct Scene {
  cv::Mat reference, test, actor;

  Scene() {
    const cv::Size size(640, 480);
    // Random rectangles over a smooth gradient, plus fine noise.
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> u(0, 255);
    reference.create(size, CV_8UC3);
    for (int r = 0; r < size.height; ++r)
      for (int c = 0; c < size.width; ++c)
        reference.at<cv::Vec3b>(r, c) = cv::Vec3b(c * 255 / size.width, r * 255 / size.height, 128);
    for (int i = 0; i < 200; ++i) {
      const cv::Point p(u(rng) * size.width / 256, u(rng) * size.height / 256);
      cv::rectangle(reference, cv::Rect(p, cv::Size(4 + u(rng) / 4, 4 + u(rng) / 4)),
                    cv::Scalar(u(rng), u(rng), u(rng)), cv::FILLED);
    }
    cv::Mat noise(size, CV_8UC3);
    cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(24));
    reference += noise;
    cv::GaussianBlur(reference, test, cv::Size(0, 0), 1.0);
    test += cv::Scalar(3, 0, -2);
    // An actor-sized ellipse (about 200x420 px, as the demo's).
    actor = cv::Mat::zeros(size, CV_8UC1);
    cv::ellipse(actor, cv::Point(320, 240), cv::Size(100, 210), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  }
};

const Scene& GetScene() {
  static const Scene scene;
  return scene;
}

// ꟻLIP itself is sequential (eval runs frames in parallel); OpenCV's filters are made so too.
void OneThread() { cv::setNumThreads(0); }

void BM_FlipMap640x480(benchmark::State& state) {
  OneThread();
  const Scene& s = GetScene();
  const FlipOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeFlipMap(options, s.test, s.reference));
  state.counters["Mpx/s"] = benchmark::Counter(640.0 * 480 * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FlipMap640x480)->Unit(benchmark::kMillisecond);

void BM_FlipActorRegion(benchmark::State& state) {
  OneThread();
  const Scene& s = GetScene();
  const FlipOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(ComputeFlip(options, s.test, s.reference, s.actor));
}
BENCHMARK(BM_FlipActorRegion)->Unit(benchmark::kMillisecond);

// The direct 2D reference on a 160x120 crop, for scale (its cost grows with the kernels' area).
void BM_FlipReference160x120(benchmark::State& state) {
  OneThread();
  const Scene& s = GetScene();
  const cv::Rect crop(240, 180, 160, 120);
  const FlipOptions options;
  for (auto _ : state)
    benchmark::DoNotOptimize(ComputeFlipMapReference(options, s.test(crop), s.reference(crop)));
}
BENCHMARK(BM_FlipReference160x120)->Unit(benchmark::kMillisecond);

// The detail ratio on the same actor region (eval computes it beside ꟻLIP).
void BM_DetailRatioActorRegion(benchmark::State& state) {
  OneThread();
  const Scene& s = GetScene();
  const DetailOptions options;
  const cv::Mat region = DetailRegion(options, s.actor);
  for (auto _ : state) benchmark::DoNotOptimize(DetailRatio(options, s.test, s.reference, region));
}
BENCHMARK(BM_DetailRatioActorRegion)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
