// Warping-based synthesis (Xu et al. 2011, §6; DESIGN.md §5): a target frame assembled from the
// database images a retrieval plan names, by moving-least-squares warps guided by the tracked mesh.
//
// Per target frame (SynthesizeFrame, a list of stages chosen by the mode; one file each):
//  1. The query mesh is posed and rasterized in the target camera: depth, facet ids, body-part
//     labels, barycentrics, coverage. Labels are extended a few pixels outside the silhouette so
//     the warps also cover the soft boundary (alpha).
//  2. Each source view (database frame + camera) is rendered the same way from its tracked pose.
//     Deghosting: source pixels within `sources.deghost_px` (scaled to the source's resolution) of
//     a depth discontinuity, or of a label discontinuity between parts that are not connected, are
//     not used.
//  3. Warp of a source into the target, per body part: constraint pairs p_i (projection of a
//     well-spread constraint vertex of the part into the target) -> q_i (its projection into the
//     source), over vertices visible in both views; a pixel uses only its own part's deformer; in a
//     band along the boundary of two connected parts both deformers are evaluated (exactly, not on
//     the grid) and their source positions blended by distance to the boundary, except across
//     occlusion edges (a depth jump in the target). A warped pixel is kept only when the source
//     pixel is foreground, carries the same part (or the neighbour in the band), and is not ghosted.
//  4. Head first from the head source, then the body: the match fills the rest, then the other
//     cameras of the match's database frame, nearest first, only where pixels are still missing,
//     each colour-adjusted to what is already there by a linear colour transform fitted on a ring
//     of overlap around the holes. Pixels of the target silhouette still empty come from F_static
//     (the query mesh projectively textured from all cameras of the first database frame, each
//     camera only inside its eroded mask and where it sees the point; per point the medoid of
//     three cameras' colours, so one camera's tracking error is outvoted; points no camera sees
//     from the nearest sampled pixel of their own body part) by Poisson blending (the hole's ring
//     free across occlusion edges).
//  5. Temporal blending in transition windows: the frame is synthesized from both sequences, the
//     second aligned to the first with DIS optical flow and blended with the plan's weight. A new
//     sequence (or frame-to-sequence hold) is colour-matched to the source of the previous target
//     frame, the correction fading out over `color_match.frames`.
//  6. Compositing: alpha from the query mesh's coverage, and within `alpha.band_px` outside the
//     target silhouette from the warped source masks where they extend beyond the source's mesh
//     (what the mesh lacks), soft ground shadows of the query mesh from
//     `shadows.lights` lights spread around `scene.light_dir`, over a background plate.
//  7. Temporal filter (full mode, an addition to the paper): each frame's actor pixels averaged
//     with the same surface points in the neighbouring frames (temporal_filter.h).
// Relighting (all modes, an addition to the paper; lighting.h): every colour a warp or F_static
// copies is multiplied by the studio lighting's irradiance at its surface point in the target
// pose over that in the source's pose (normal and self-shadow from the main light), and divided
// by the source camera's colour response; the lighting is fitted once per database (cached
// beside the plan, or in DB/lighting.json with --cache-lighting; database_lighting.h). The filter relights its taps to the centre frame's pose.
// Modes: `full` (all of the above), `static` (F_static only), `best-frame` (per frame the plan's
// best-visibility frame and its nearest cameras, no head source, no temporal blending, colour
// matching of sequences or temporal filter).
// Every frame depends only on the plan, the database and the query (and, filtered, on the frames
// of its window, which are synthesized with it): frames can be rendered in any
// order and range with identical results.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/plan_frames.h"
#include "vbc/synthesis/synth_options.h"
#include "vbc/synthesis/synth_result.h"
#include "vbc/util/json_io.h"

namespace vbc {

namespace synthesis {
struct SynthContext;  // synth_context.h
}  // namespace synthesis

class Synthesizer {
 public:
  // Loads what every frame shares: the plan's frames, the evaluated query, constraint vertices,
  // F_static. `plan` is the retrieval plan (ReadPlan); the database must be the plan's (its
  // sequences and cameras are checked), `query` the plan's query. InputError otherwise.
  // `plan_source` names the plan file in errors.
  Synthesizer(const SynthOptions& options, const Database& database, const Actor& actor,
              const Plan& plan, const QueryEvaluation& query, std::filesystem::path query_source,
              const std::string& plan_source = "plan");
  ~Synthesizer();

  int num_frames() const { return static_cast<int>(frames_.size()); }
  const PlanFrame& plan_frame(int t) const { return frames_[t]; }
  const Camera& target_camera(int t) const;

  // Synthesizes target frame t over `background` (CV_8UC3 of the target size, or empty for the
  // options' colour). Thread-safe; deterministic.
  // Unfiltered: the temporal filter needs the neighbours (SynthesizeFrames).
  FrameSynthResult SynthesizeFrame(int t, const cv::Mat& background) const;

  // Whether frames are filtered along the surface (full mode, radius > 0), and over how many
  // frames on each side.
  int temporal_filter_radius() const;

  // The frames whose unfiltered synthesis (and background plate) finishing `frames` needs, sorted:
  // `frames` themselves and, in full mode, the taps of their filter windows.
  std::vector<int> FramesNeeded(const std::vector<int>& frames) const;

  // Frame t's filter window: the frames it averages, itself included, sorted ({t} without the filter).
  std::vector<int> TapsOf(int t) const;

  // The target frames `frames` (distinct, any order), finished: synthesized on all threads and, in
  // full mode, temporally filtered (the frames of each window are synthesized as well and dropped
  // once no later frame needs them). `emit(k, result)` receives frames[k]'s result, from any
  // thread, in no fixed order; `background(t)` gives frame t's plate (empty = the options' colour).
  // Identical pixels for any subset and order of frames.
  void SynthesizeFrames(const std::vector<int>& frames, const std::function<cv::Mat(int)>& background,
                        const std::function<void(int64_t, FrameSynthResult&&)>& emit) const;

  // Source views loaded so far (decoded, rendered) and loads answered by the cache
  // (SourceViewOptions::cache_mb).
  struct SourceCacheStats {
    int64_t loads = 0, hits = 0;
    double used_mb = 0;
  };
  SourceCacheStats source_cache_stats() const;

  // The relighting's lighting model (lighting.h; invalid when relighting is off or the database
  // gave too little to fit it) and where it came from: {"relight", "source": "cache" | "fitted",
  // "file", "model", the fit's statistics}.
  const LightingModel& lighting() const;
  Json LightingSummary() const;

 private:
  SynthOptions options_;
  std::vector<PlanFrame> frames_;
  std::unique_ptr<synthesis::SynthContext> ctx_;
  Json lighting_summary_;
};

}  // namespace vbc
