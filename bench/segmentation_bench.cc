// Segmentation (`vbc db segment`) per camera view and per time step, 2 threads.
//
// Setup (once, about 5 s): the sample actor filmed by the small8 rig (8 cameras, 640x480) doing
// builtin:walk, 8 frames, with the studio's plates; the true pose's silhouette stands in for the
// tracked mesh (the prior). Each view is also enlarged to 1920x1080 (cubic) for the cost at the
// resolution of real footage.
//
// BM_Subtract/<1080p>: background subtraction with shadow suppression of one view.
// BM_SegmentView/<prior>/<1080p>: the whole per-view segmentation (subtraction, clean-up, and
// with prior = 1 the GrabCut refinement); a time step of 8 cameras costs 8 of these.
// BM_MedianPlate/<1080p>: the temporal median of 31 frames, one camera.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/silhouette.h"
#include "vbc/database/plate_files.h"
#include "vbc/segmentation/segment_view.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
constexpr int kThreads = 2;
constexpr int kFrames = 8;

struct View {
  cv::Mat image, plate, prior;
};

struct Setup {
  std::vector<View> views[2];  // [0] 640x480, [1] 1920x1080
};

View Enlarge(const View& v) {
  const cv::Size size(1920, 1080);
  View out;
  cv::resize(v.image, out.image, size, 0, 0, cv::INTER_CUBIC);
  cv::resize(v.plate, out.plate, size, 0, 0, cv::INTER_CUBIC);
  cv::resize(v.prior, out.prior, size, 0, 0, cv::INTER_NEAREST);
  return out;
}

Setup& GetSetup() {
  static Setup* setup = [] {
    auto* s = new Setup;
    const Actor actor = BuildSampleActor(SampleActorOptions{}, nullptr);
    const fs::path dir = fs::temp_directory_path() / "vbc_segmentation_bench";
    fs::remove_all(dir);
    CaptureOptions capture;
    capture.motions = {"builtin:walk"};
    capture.frames = std::to_string(kFrames);
    capture.fps = 30;
    capture.untracked = true;
    capture.quiet = true;
    CaptureDatabase(capture, actor, dir / "db");
    const Database db = Database::Open(dir / "db");
    const int id = db.Sequences().front().id;
    for (int f = 0; f < kFrames; ++f) {
      const Pose pose = db.LoadFramePose(id, f, PoseKind::kTrue)->pose;
      for (int c = 0; c < db.NumCameras(); ++c) {
        View v{db.ReadImage(id, f, c), db.ReadPlate(c), RenderSilhouette(actor, db.Cameras()[c], pose)};
        s->views[1].push_back(Enlarge(v));
        s->views[0].push_back(std::move(v));
      }
    }
    fs::remove_all(dir);
    return s;
  }();
  return *setup;
}

void BM_Subtract(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  const std::vector<View>& views = GetSetup().views[state.range(0)];
  size_t i = 0;
  for (auto _ : state) {
    const View& v = views[i++ % views.size()];
    benchmark::DoNotOptimize(SubtractBackground(SubtractionOptions{}, v.image, v.plate).noise_sigma);
  }
}
BENCHMARK(BM_Subtract)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SegmentView(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  const std::vector<View>& views = GetSetup().views[state.range(1)];
  const bool prior = state.range(0) != 0;
  size_t i = 0;
  for (auto _ : state) {
    const View& v = views[i++ % views.size()];
    benchmark::DoNotOptimize(SegmentView(SegmentationOptions{}, v.image, v.plate, prior ? v.prior : cv::Mat()).mask.data);
  }
}
BENCHMARK(BM_SegmentView)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MedianPlate(benchmark::State& state) {
  ThreadLimit limit(kThreads);
  const std::vector<View>& views = GetSetup().views[state.range(0)];
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 31; ++i) frames.push_back(views[(i * 8) % views.size()].image);
  for (auto _ : state) benchmark::DoNotOptimize(MedianPlate(frames).data);
}
BENCHMARK(BM_MedianPlate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
