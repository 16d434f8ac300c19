#include "vbc/synthesis/synth.h"

#include <algorithm>
#include <map>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "vbc/body/mesh.h"
#include "vbc/synthesis/body.h"
#include "vbc/synthesis/color_match.h"
#include "vbc/synthesis/compositing.h"
#include "vbc/synthesis/database_lighting.h"
#include "vbc/synthesis/detail_transfer.h"
#include "vbc/synthesis/head.h"
#include "vbc/synthesis/part_warp.h"
#include "vbc/synthesis/static_fill.h"
#include "vbc/synthesis/static_texture.h"
#include "vbc/synthesis/synth_context.h"
#include "vbc/synthesis/target_view.h"
#include "vbc/synthesis/transition_blend.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {

namespace synthesis {

SynthContext::SynthContext() = default;
SynthContext::~SynthContext() = default;

namespace {

// ---- Stages: each paints its part of the frame; false = it had nothing to do (not timed) -----

// The body's sources of full mode: the plan's match and its other cameras, the match warped over
// everything it may fill (the head's colour fit and the body share it).
bool WarpPlanMatch(const SynthContext& ctx, FrameState* frame) {
  frame->match = frame->plan->match;
  frame->others = frame->plan->others;
  frame->match_warp = Warp(ctx, frame->tv, *ctx.sources->Load(frame->match), frame->canvas.want);
  return true;
}

// Best-frame mode's: the plan's best-visibility frame and its nearest cameras.
bool WarpBestFrame(const SynthContext& ctx, FrameState* frame) {
  frame->match = frame->plan->best_frame;
  frame->others = frame->plan->best_frame_others;
  frame->match_warp = Warp(ctx, frame->tv, *ctx.sources->Load(frame->match), frame->canvas.want);
  return true;
}

// The alternates, warped once (over the band too, where they vote on alpha): the body and a
// transition's partner both fuse them.
bool WarpAlternates(const SynthContext& ctx, FrameState* frame) {
  const std::vector<SourceRef>& alternates = frame->plan->alternates;
  for (size_t k = 0; k < alternates.size() && static_cast<int>(k) < ctx.options.body.alternates; ++k)
    frame->alternates.push_back(Warp(ctx, frame->tv, *ctx.sources->Load(alternates[k]), frame->canvas.want));
  return true;
}

bool PaintBodyStage(const SynthContext& ctx, FrameState* frame) {
  BodySources sources;
  sources.match = frame->match;
  sources.others = frame->others;
  sources.match_warp = &frame->match_warp;
  sources.alternates = &frame->alternates;
  sources.label = "body";
  PaintBody(ctx, frame->tv, sources, &frame->canvas);
  frame->canvas.stats.hidden_pixels = frame->match_warp.hidden_pixels;
  return true;
}

struct Stage {
  const char* name;  // its key in FrameSynthStats::stage_ms
  bool (*run)(const SynthContext& ctx, FrameState* frame);
};

// The stages of each mode after the target view, in order (DESIGN.md §5).
const std::vector<Stage>& StagesOf(SynthMode mode) {
  static const std::vector<Stage> full = {
      {"match", WarpPlanMatch},         {"head", PaintHead},
      {"alternates", WarpAlternates},   {"body", PaintBodyStage},
      {"color_match", MatchRunColours}, {"temporal_blend", BlendTransition},
      {"static", FillHolesFromStatic},  {"composite", Composite}};
  static const std::vector<Stage> best_frame = {
      {"match", WarpBestFrame}, {"body", PaintBodyStage}, {"static", FillHolesFromStatic}, {"composite", Composite}};
  static const std::vector<Stage> static_only = {{"static", PaintStatic}, {"composite", CompositeStatic}};
  switch (mode) {
    case SynthMode::kFull: return full;
    case SynthMode::kBestFrame: return best_frame;
    case SynthMode::kStatic: return static_only;
  }
  return full;
}

// Frame t's target view, its background (the options' colour when `background` is empty) and an
// empty canvas.
void StartFrame(const SynthContext& ctx, int t, const cv::Mat& background, FrameState* frame) {
  const SynthOptions& o = ctx.options;
  frame->t = t;
  frame->plan = &(*ctx.frames)[t];
  frame->tv = PrepareTarget(ctx, t);
  const TargetView& tv = frame->tv;
  const int w = tv.view.width, h = tv.view.height;
  FrameCanvas& canvas = frame->canvas;
  canvas.stats.silhouette_pixels = cv::countNonZero(tv.silhouette);
  if (background.empty()) {
    const cv::Vec3b& c = o.scene.background_color;
    frame->background = cv::Mat(h, w, CV_8UC3, cv::Scalar(c[0], c[1], c[2]));
  } else {
    if (background.size() != cv::Size(w, h) || background.type() != CV_8UC3)
      VBC_THROW_INPUT("background {}x{} does not match the target {}x{}", background.cols, background.rows, w, h);
    frame->background = background.clone();
  }
  canvas.acc = cv::Mat::zeros(h, w, CV_8UC3);
  canvas.valid = cv::Mat::zeros(h, w, CV_8UC1);
  // Alpha of the pixels warps fill comes from the warped source masks; F_static pixels keep the
  // query mesh's coverage.
  canvas.alpha_warp = tv.coverage.clone();
  canvas.want = tv.ext_label != kNone;
  canvas.ghost_mask = cv::Mat::zeros(h, w, CV_8UC1);
  if (o.debug_layers) canvas.debug_sources = cv::Mat::zeros(h, w, CV_8UC3);
}

}  // namespace
}  // namespace synthesis

using synthesis::SynthContext;

Synthesizer::Synthesizer(const SynthOptions& options, const Database& database, const Actor& actor, const Plan& plan,
                         const QueryEvaluation& query, std::filesystem::path query_source,
                         const std::string& plan_source)
    : options_(options), ctx_(std::make_unique<SynthContext>()) {
  options.Check();
  frames_ = ParsePlanFrames(plan, database, plan_source);
  options_.temporal_filter.num_frames = static_cast<int>(frames_.size());
  if (static_cast<int>(query.frames.size()) != static_cast<int>(frames_.size()))
    throw InputError(query_source.string(), "",
                     fmt::format("the query has {} frames, the plan {}: not the plan's query", query.frames.size(),
                                 frames_.size()));
  if (actor.mesh.num_faces() != database.num_facets())
    throw InputError(database.folder().string(), "",
                     fmt::format("the actor has {} facets, the database {}", actor.mesh.num_faces(), database.num_facets()));
  SynthContext& ctx = *ctx_;
  ctx.database = &database;
  ctx.actor = &actor;
  ctx.options = options;
  ctx.query_frames = query.frames;
  ctx.frames = &frames_;
  ctx.cameras = database.Cameras();
  ctx.closed_faces = ClosedSurfaceFaces(actor.mesh);
  ctx.constraints = synthesis::ConstraintVertices(actor, options.warp.constraints_per_part);
  ctx.shadow_caster = synthesis::MakeShadowCaster(actor, synthesis::kShadowCasterCellM);
  ctx.is_face_facet.assign(actor.mesh.num_faces(), 0);
  for (int f : actor.face_faces) ctx.is_face_facet[f] = 1;
  ctx.connected = synthesis::MakeConnectedParts();
  ctx.sources = std::make_unique<synthesis::SourceViews>(options.sources, &database, &actor, &ctx.cameras,
                                                         &ctx.closed_faces, &ctx.connected, &ctx.relighter);
  const std::vector<SequenceInfo> sequences = database.Sequences();
  if (sequences.empty()) throw InputError(database.folder().string(), "", "the database has no sequences");
  if (options.relight.enabled) {
    ctx.relighter = synthesis::Relighter(synthesis::DatabaseLighting(database, actor, ctx.connected, options,
                                                                     ctx.closed_faces, ctx.shadow_caster,
                                                                     &lighting_summary_),
                                         &actor, &ctx.shadow_caster, options.relight.max_gain);
  }
  lighting_summary_["relight"] = ctx.relighter.enabled();
  // F_static from the first frame of the first sequence.
  ctx.f_static = std::make_unique<const synthesis::StaticTexture>(ctx, sequences.front());
}

Synthesizer::~Synthesizer() = default;

const Camera& Synthesizer::target_camera(int t) const { return ctx_->query_frames[t].camera; }

FrameSynthResult Synthesizer::SynthesizeFrame(int t, const cv::Mat& background) const {
  VBC_CHECK(t >= 0 && t < num_frames());
  Timer timer;
  synthesis::FrameState frame;
  frame.keep_filter_inputs = temporal_filter_radius() > 0;
  synthesis::StartFrame(*ctx_, t, background, &frame);
  std::map<std::string, double>& stage_ms = frame.canvas.stats.stage_ms;
  stage_ms["target"] += timer.ElapsedMs();
  timer.Restart();
  for (const synthesis::Stage& stage : synthesis::StagesOf(options_.mode)) {
    if (!stage.run(*ctx_, &frame)) continue;  // its time goes to the next stage that runs
    stage_ms[stage.name] += timer.ElapsedMs();
    timer.Restart();
  }
  frame.result.stats = std::move(frame.canvas.stats);
  return std::move(frame.result);
}

const LightingModel& Synthesizer::lighting() const { return ctx_->relighter.model(); }
Json Synthesizer::LightingSummary() const { return lighting_summary_; }

Synthesizer::SourceCacheStats Synthesizer::source_cache_stats() const {
  const synthesis::SourceViews& views = *ctx_->sources;
  return {views.loads(), views.hits(), views.used_bytes() / 1048576.0};
}

int Synthesizer::temporal_filter_radius() const {
  return options_.mode == SynthMode::kFull ? options_.temporal_filter.radius : 0;
}

std::vector<int> Synthesizer::TapsOf(int t) const {
  const int radius = temporal_filter_radius();
  std::vector<int> taps;
  for (int s = std::max(0, t - 2 * radius); s <= std::min(num_frames() - 1, t + 2 * radius); ++s) {
    if (options_.temporal_filter.TapWeight(t, s) > 0) taps.push_back(s);
  }
  return taps;
}

std::vector<int> Synthesizer::FramesNeeded(const std::vector<int>& frames) const {
  std::vector<int> needed;
  for (int t : frames) {
    for (int s : TapsOf(t)) needed.push_back(s);
  }
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  return needed;
}

void Synthesizer::SynthesizeFrames(const std::vector<int>& frames, const std::function<cv::Mat(int)>& background,
                                   const std::function<void(int64_t, FrameSynthResult&&)>& emit) const {
  for (int t : frames) VBC_CHECK(t >= 0 && t < num_frames());
  const int radius = temporal_filter_radius();
  if (radius == 0) {
    ParallelFor(static_cast<int64_t>(frames.size()),
                [&](int64_t k) { emit(k, SynthesizeFrame(frames[k], background(frames[k]))); });
    return;
  }
  // In order of time, in blocks: the unfiltered frames a block's windows need, then the block.
  std::vector<int64_t> order(frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return frames[a] < frames[b]; });
  const size_t block = 24;
  std::map<int, FrameSynthResult> raw;
  const std::vector<Vec3i>& faces = ctx_->actor->mesh.faces;
  for (size_t begin = 0; begin < order.size(); begin += block) {
    const size_t end = std::min(order.size(), begin + block);
    std::vector<int> needed;
    for (size_t i = begin; i < end; ++i) {
      for (int s : TapsOf(frames[order[i]])) {
        if (!raw.count(s)) needed.push_back(s);
      }
    }
    std::sort(needed.begin(), needed.end());
    needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
    std::vector<FrameSynthResult> fresh(needed.size());
    ParallelFor(static_cast<int64_t>(needed.size()),
                [&](int64_t j) { fresh[j] = SynthesizeFrame(needed[j], background(needed[j])); });
    for (size_t j = 0; j < needed.size(); ++j) raw.emplace(needed[j], std::move(fresh[j]));

    ParallelFor(static_cast<int64_t>(end - begin), [&](int64_t i) {
      const int64_t k = order[begin + i];
      const int t = frames[k];
      Timer timer;
      auto input = [&](int s) {
        const FrameSynthResult& r = raw.at(s);
        return FilterInput{s, &r.bgr, &r.alpha, r.surface.get(), r.backdrop.empty() ? nullptr : &r.backdrop};
      };
      std::vector<FilterInput> window;
      for (int s : TapsOf(t)) {
        if (s != t) window.push_back(input(s));
      }
      FrameSynthResult result = raw.at(t);  // shares the unfiltered images, which are not changed
      result.bgr = FilterAlongSurface(options_.temporal_filter, faces, input(t), window, &result.stats.filtered_pixels,
                                      static_cast<float>(options_.relight.max_gain));
      if (options_.temporal_filter.detail_px > 0) {
        const FrameSynthResult& unfiltered = raw.at(t);
        synthesis::KeepDetail(unfiltered.bgr, unfiltered.alpha, cv::boundingRect(unfiltered.alpha),
                              options_.temporal_filter.detail_px, &result.bgr);
      }
      result.surface.reset();
      result.backdrop.release();
      result.stats.stage_ms["temporal_filter"] += timer.ElapsedMs();
      emit(k, std::move(result));
    });
    // Drop what no later frame's window reaches.
    if (end < order.size()) {
      const int keep_from = frames[order[end]] - 2 * radius;
      raw.erase(raw.begin(), raw.lower_bound(keep_from));
    }
  }
}

}  // namespace vbc
