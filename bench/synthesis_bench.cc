// Synthesis (paper §6) per target frame at 640x480 on 2 threads, frames in parallel as `vbc synth`
// runs them (Synthesizer::SynthesizeFrames: full mode includes the temporal filter, whose window
// frames are synthesized once each).
//
// Setup (once, about a minute): the sample actor filmed by the small8 rig (8 cameras, 640x480,
// 30 fps) performing walk, wave and punch, 30 frames each; a 40-frame kick query seen by a fixed
// camera placed so the actor is about 400 px tall; its plan by RunRetrieve.
//
// BM_SynthFull reports ms_per_frame, the per-stage breakdown (FrameSynthStats::stage_ms averaged
// over frames, summed over the stages' own threads), and in the same run the floor: cv::remap of
// the very source views each frame used (head source, match, alternates, the filling cameras; image and mask,
// already decoded) into the target size with a precomputed map, and full / floor. The floor with
// decoding (ReadImage + ReadMask per view) is reported too. BM_SynthStatic and BM_SynthBestFrame
// report their per-frame times.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <numeric>
#include <memory>

#include <opencv2/imgproc.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/body/skinning.h"
#include "vbc/database/catalog.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/pipeline/capture.h"
#include "vbc/query/query.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth.h"
#include "vbc/synthesis/temporal_filter.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

constexpr int kThreads = 2;
constexpr int kQueryFrames = 40;
constexpr int kWidth = 640, kHeight = 480;
constexpr double kActorPixels = 400;

struct Setup {
  std::unique_ptr<Actor> actor;
  std::unique_ptr<Database> database;
  Plan plan;
  QueryEvaluation query;
  fs::path query_file;
  double actor_px = 0;      // mean projected height of the actor over the query
  double camera_distance_m = 0;
};

// Height in pixels of the actor's silhouette in frame t of the query.
double ProjectedHeight(const Actor& actor, const QueryFrame& frame) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, frame.pose), &positions, nullptr);
  RasterOptions ro;
  ro.compute_labels = false;
  ro.compute_coverage = false;
  RasterBuffers b;
  Rasterize(ro, frame.camera, positions, actor.mesh.faces, {}, &b);
  int top = b.height, bottom = -1;
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) {
      if (b.face_id[b.Index(x, y)] >= 0) top = std::min(top, y), bottom = std::max(bottom, y);
    }
  }
  return bottom >= top ? bottom - top + 1 : 0;
}

Query FixedQuery(const fs::path& bvh, double distance_m) {
  Query q;
  q.motion_file = bvh;
  q.fps = 30;
  q.width = kWidth;
  q.height = kHeight;
  q.frames = fmt::format("0:{}", kQueryFrames);
  FixedPathOptions fixed;
  fixed.position_in_world = Vec3d(0.35 * distance_m, 0.95, 0.94 * distance_m);
  fixed.target_in_world = Vec3d(0, 0.9, 0);
  fixed.vertical_fov_deg = 40;
  q.camera_path = CameraPath::Fixed(fixed);
  return q;
}

const Setup* GetSetup() {
  static const Setup* setup = []() -> Setup* {
    if (!fs::exists(SampleActorOptions{}.mesh_file)) return nullptr;
    auto s = new Setup;
    s->actor = std::make_unique<Actor>(BuildSampleActor(SampleActorOptions{}, nullptr));
    const fs::path dir = fs::temp_directory_path() / "vbc_synthesis_bench";
    fs::create_directories(dir);
    // The capture is kept between runs (CaptureDatabase resumes: nothing is re-rendered).
    CaptureOptions capture;
    capture.rig = "small8";
    capture.motions = {"builtin:walk", "builtin:wave", "builtin:punch"};
    capture.frames = "30";
    capture.fps = 30;
    capture.quiet = true;
    CaptureDatabase(capture, *s->actor, dir / "db");

    // A kick (not in the database) seen by a fixed camera, moved until the actor is ~400 px tall.
    const fs::path bvh = dir / "kick.bvh";
    WriteBvh(bvh, MakeBasicMotion("kick", BasicMotionOptions{}));
    s->query_file = dir / "query.json";
    double distance = 2.4;
    for (int round = 0; round < 3; ++round) {
      const QueryEvaluation eval = EvaluateQuery(FixedQuery(bvh, distance), *s->actor);
      double sum = 0;
      for (const QueryFrame& f : eval.frames) sum += ProjectedHeight(*s->actor, f);
      s->actor_px = sum / eval.frames.size();
      distance *= s->actor_px / kActorPixels;
    }
    const Query query = FixedQuery(bvh, distance);
    s->camera_distance_m = distance;
    WriteQuery(s->query_file, query);
    s->query = EvaluateQuery(query, *s->actor);
    double sum = 0;
    for (const QueryFrame& f : s->query.frames) sum += ProjectedHeight(*s->actor, f);
    s->actor_px = sum / s->query.frames.size();

    RetrieveCommandOptions ro;
    ro.database = dir / "db";
    ro.query = s->query_file;
    ro.output = dir / "plan.json";
    ro.quiet = true;
    s->plan = RunRetrieve(ro);
    s->database = std::make_unique<Database>(Database::Open(dir / "db", true));
    return s;
  }();
  return setup;
}

// The source views frame t used: head source (when it filled pixels), match, filling cameras.
std::vector<SourceRef> UsedViews(const PlanFrame& p, const FrameSynthStats& stats, int alternates) {
  std::vector<SourceRef> views;
  for (const auto& [label, pixels] : stats.filled_by) {
    // The alternates are warped whenever they are used, also where they fill nothing.
    if (label == "body:alternates") {
      for (size_t k = 0; k < p.alternates.size() && static_cast<int>(k) < alternates; ++k) views.push_back(p.alternates[k]);
    }
    if (pixels == 0) continue;
    if (label == "head" && p.head) views.push_back(*p.head);
    if (label == "body:match") views.push_back(p.match);
    for (const SourceRef& o : p.others) {
      if (label == fmt::format("body:camera{}", o.camera)) views.push_back(o);
    }
  }
  return views;
}

// A smooth warp-like backward map of the target size into a source of `source` size.
cv::Mat FloorMap(cv::Size target, cv::Size source) {
  cv::Mat map(target, CV_32FC2);
  for (int y = 0; y < target.height; ++y) {
    for (int x = 0; x < target.width; ++x) {
      const float u = 0.5f * source.width + 0.95f * (x - 0.5f * target.width) + 3.0f * std::sin(y * 0.02f);
      const float v = 0.5f * source.height + 0.95f * (y - 0.5f * target.height) + 3.0f * std::cos(x * 0.02f);
      map.at<cv::Vec2f>(y, x) = cv::Vec2f(u, v);
    }
  }
  return map;
}

void RemapView(const cv::Mat& map, const cv::Mat& image, const cv::Mat& mask) {
  cv::Mat warped, warped_mask;
  cv::remap(image, warped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  cv::remap(mask, warped_mask, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  benchmark::DoNotOptimize(warped.data);
  benchmark::DoNotOptimize(warped_mask.data);
}

void AddSetupCounters(benchmark::State& state, const Setup& s) {
  state.counters["actor_px"] = s.actor_px;
  state.counters["camera_m"] = s.camera_distance_m;
  state.counters["frames"] = static_cast<double>(s.query.frames.size());
}

// The setup, or nullptr with the benchmark marked skipped.
const Setup* SetupOrSkip(benchmark::State& state) {
  const Setup* s = GetSetup();
  if (s == nullptr) state.SkipWithError("human.zae absent (install assimp-testmodels)");
  return s;
}

void BM_SynthFull(benchmark::State& state) {
  const Setup* s = SetupOrSkip(state);
  if (s == nullptr) return;
  ThreadLimit limit(kThreads);
  const int n = static_cast<int>(s->query.frames.size());
  const Camera& cam0 = s->database->Cameras()[0];
  const cv::Mat map = FloorMap(cv::Size(kWidth, kHeight), cv::Size(cam0.width, cam0.height));
  double full_ms = 0, floor_ms = 0, floor_decode_ms = 0, views = 0, loads = 0, reused = 0;
  std::map<std::string, double> stage_ms;
  int iterations = 0;
  for (auto _ : state) {
    // A fresh synthesizer each iteration (its cache of run colour transforms starts empty).
    SynthOptions options;
    options.relight.enabled = state.range(0) != 0;
    const Synthesizer synth(options, *s->database, *s->actor, s->plan, s->query, s->query_file);
    std::vector<FrameSynthStats> stats(n);
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    Timer timer;
    // Finished frames, as vbc synth makes them: synthesized, then filtered along the surface.
    synth.SynthesizeFrames(all, [](int) { return cv::Mat(); },
                           [&](int64_t k, FrameSynthResult&& r) { stats[k] = std::move(r.stats); });
    const double full = timer.ElapsedMs();
    state.SetIterationTime(full / 1000);
    full_ms += full;
    const Synthesizer::SourceCacheStats cache = synth.source_cache_stats();
    loads += cache.loads;
    reused += cache.hits;

    // The floor: the same views, decoded outside the timing, remapped into the target.
    std::vector<std::vector<std::pair<cv::Mat, cv::Mat>>> loaded(n);
    std::vector<std::vector<SourceRef>> used(n);
    for (int t = 0; t < n; ++t) {
      used[t] = UsedViews(synth.plan_frame(t), stats[t], options.body.alternates);
      views += used[t].size();
      for (const SourceRef& r : used[t])
        loaded[t].push_back({s->database->ReadImage(r.sequence_id, r.frame, r.camera),
                             s->database->ReadMask(r.sequence_id, r.frame, r.camera)});
    }
    timer.Restart();
    ParallelFor(n, [&](int64_t t) {
      for (const auto& [image, mask] : loaded[t]) RemapView(map, image, mask);
    });
    floor_ms += timer.ElapsedMs();
    timer.Restart();
    ParallelFor(n, [&](int64_t t) {
      for (const SourceRef& r : used[t])
        RemapView(map, s->database->ReadImage(r.sequence_id, r.frame, r.camera),
                  s->database->ReadMask(r.sequence_id, r.frame, r.camera));
    });
    floor_decode_ms += timer.ElapsedMs();
    for (const FrameSynthStats& st : stats) {
      for (const auto& [k, v] : st.stage_ms) stage_ms[k] += v;
    }
    ++iterations;
  }
  const double frames = static_cast<double>(n) * iterations;
  state.counters["ms_per_frame"] = full_ms / frames;
  state.counters["floor_ms_per_frame"] = floor_ms / frames;
  state.counters["full_over_floor"] = full_ms / floor_ms;
  state.counters["floor_decode_ms_per_frame"] = floor_decode_ms / frames;
  state.counters["full_over_floor_decode"] = full_ms / floor_decode_ms;
  state.counters["views_per_frame"] = views / frames;
  state.counters["source_loads_per_frame"] = loads / frames;  // decoded and rendered
  state.counters["source_reuses_per_frame"] = reused / frames;  // answered by the source cache
  for (const auto& [k, v] : stage_ms) state.counters["stage_" + k + "_ms"] = v / frames;
  AddSetupCounters(state, *s);
}
// Argument: relighting on (1, the default) or off (0), to show its cost.
BENCHMARK(BM_SynthFull)->ArgName("relight")->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(2);

// The temporal filter alone (FilterAlongSurface, relit taps as in full mode): every query frame
// filtered over its window of unfiltered frames, which are synthesized once before the timing.
void BM_TemporalFilter(benchmark::State& state) {
  const Setup* s = SetupOrSkip(state);
  if (s == nullptr) return;
  ThreadLimit limit(kThreads);
  const int n = static_cast<int>(s->query.frames.size());
  const SynthOptions options;
  const Synthesizer synth(options, *s->database, *s->actor, s->plan, s->query, s->query_file);
  std::vector<FrameSynthResult> raw(n);
  ParallelFor(n, [&](int64_t t) { raw[t] = synth.SynthesizeFrame(static_cast<int>(t), cv::Mat()); });
  auto input = [&](int t) {
    const FrameSynthResult& r = raw[t];
    return FilterInput{t, &r.bgr, &r.alpha, r.surface.get(), r.backdrop.empty() ? nullptr : &r.backdrop};
  };
  std::vector<std::vector<FilterInput>> windows(n);
  double taps = 0, actor_pixels = 0;
  for (int t = 0; t < n; ++t) {
    for (int u : synth.TapsOf(t)) {
      if (u != t) windows[t].push_back(input(u));
    }
    taps += static_cast<double>(windows[t].size());
    actor_pixels += cv::countNonZero(raw[t].alpha);
  }
  std::vector<int> filtered(n);
  double ms = 0;
  int iterations = 0;
  for (auto _ : state) {
    Timer timer;
    ParallelFor(n, [&](int64_t t) {
      benchmark::DoNotOptimize(FilterAlongSurface(options.temporal_filter, s->actor->mesh.faces, input(static_cast<int>(t)),
                                                  windows[t], &filtered[t], static_cast<float>(options.relight.max_gain))
                                   .data);
    });
    const double elapsed = timer.ElapsedMs();
    state.SetIterationTime(elapsed / 1000);
    ms += elapsed;
    ++iterations;
  }
  state.counters["ms_per_frame"] = ms / (static_cast<double>(n) * iterations);
  state.counters["taps_per_frame"] = taps / n;
  state.counters["actor_px_per_frame"] = actor_pixels / n;
  state.counters["filtered_px_per_frame"] = std::accumulate(filtered.begin(), filtered.end(), 0.0) / n;
  AddSetupCounters(state, *s);
}
BENCHMARK(BM_TemporalFilter)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(5);

void BM_SynthMode(benchmark::State& state, SynthMode mode) {
  const Setup* s = SetupOrSkip(state);
  if (s == nullptr) return;
  ThreadLimit limit(kThreads);
  const int n = static_cast<int>(s->query.frames.size());
  SynthOptions options;
  options.mode = mode;
  double ms = 0;
  int iterations = 0;
  for (auto _ : state) {
    const Synthesizer synth(options, *s->database, *s->actor, s->plan, s->query, s->query_file);
    Timer timer;
    ParallelFor(n, [&](int64_t t) { benchmark::DoNotOptimize(synth.SynthesizeFrame(static_cast<int>(t), cv::Mat()).bgr.data); });
    const double elapsed = timer.ElapsedMs();
    state.SetIterationTime(elapsed / 1000);
    ms += elapsed;
    ++iterations;
  }
  state.counters["ms_per_frame"] = ms / (static_cast<double>(n) * iterations);
  AddSetupCounters(state, *s);
}
BENCHMARK_CAPTURE(BM_SynthMode, static, SynthMode::kStatic)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(2);
BENCHMARK_CAPTURE(BM_SynthMode, best_frame, SynthMode::kBestFrame)->Unit(benchmark::kMillisecond)->UseManualTime()->Iterations(2);

}  // namespace
}  // namespace vbc

BENCHMARK_MAIN();
