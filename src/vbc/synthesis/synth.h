// Warping-based synthesis (Xu et al. 2011, §6; DESIGN.md §5): a target frame assembled from the
// database images a retrieval plan names, by moving-least-squares warps guided by the tracked mesh.
//
// Per target frame (SynthesizeFrame):
//  1. The query mesh is posed and rasterized in the target camera: depth, facet ids, body-part
//     labels, barycentrics, coverage. Labels are extended a few pixels outside the silhouette so
//     the warps also cover the soft boundary (alpha).
//  2. Each source view (database frame + camera) is rendered the same way from its tracked pose.
//     Deghosting: source pixels within `deghost_px` (scaled to the source's resolution) of a depth discontinuity, or of a label
//     discontinuity between parts that are not connected, are not used.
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
//     frame, the correction fading out over `color_match_frames`.
//  6. Compositing: alpha from the query mesh's coverage, and within `alpha_band_px` outside the
//     target silhouette from the warped source masks where they extend beyond the source's mesh
//     (what the mesh lacks), soft ground shadows of the query mesh from
//     `shadow_lights` lights spread around `shadow_light_dir`, over a background plate.
//  7. Temporal filter (full mode, an addition to the paper): each frame's actor pixels averaged
//     with the same surface points in the neighbouring frames (temporal_filter.h).
// Relighting (all modes, an addition to the paper; lighting.h): every colour a warp or F_static
// copies is multiplied by the studio lighting's irradiance at its surface point in the target
// pose over that in the source's pose (normal and self-shadow from the main light), and divided
// by the source camera's colour response; the lighting is fitted once per database (cached in
// DB/lighting.json). The filter relights its taps to the centre frame's pose.
// Modes: `full` (all of the above), `static` (F_static only), `best-frame` (per frame the plan's
// best-visibility frame and its nearest cameras, no head source, no temporal blending, colour
// matching of sequences or temporal filter).
// Every frame depends only on the plan, the database and the query (and, filtered, on the frames
// of its window, which are synthesized with it): frames can be rendered in any
// order and range with identical results.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/lighting.h"
#include "vbc/synthesis/mls.h"
#include "vbc/synthesis/temporal_filter.h"
#include "vbc/util/json_io.h"

namespace vbc {

enum class SynthMode { kFull, kStatic, kBestFrame };
std::string ToString(SynthMode mode);
SynthMode SynthModeFromString(const std::string& name);  // InputError lists the names

// Rigid MLS with alpha = 2: on the studio tests it follows the mesh better than alpha = 1 (+0.2 dB).
inline MlsOptions DefaultSynthMls() {
  MlsOptions o;
  o.alpha = 2.0;
  return o;
}

// Colour fits of synthesis: the overlaps are rings around holes and the body under the head, whose
// colours span too little of colour space to pin down a full 3x3, so the ridge keeps A near the
// identity and the fit is mostly the offset (sample actor, Boxing orbit: ridge 1 gives +0.28 dB
// and lower tDE than 1e-4, which did worse than no adjustment at all).
inline ColorFitOptions DefaultSynthColorFit() {
  ColorFitOptions o;
  o.ridge_lambda = 1.0;
  return o;
}

// Most cameras that vote on an F_static colour (SynthOptions::static_vote).
constexpr int kMaxStaticVote = 8;

struct SynthOptions {
  SynthMode mode = SynthMode::kFull;
  MlsOptions mls = DefaultSynthMls(); // rigid, alpha 2 (more local than the paper's 1), grid 8
  int constraints_per_part = 96;     // well-spread constraint vertices per body part, >= 3
  // Deghosting radius in pixels of a 1296-pixel-wide image (the paper's cameras; paper: 4 to 8),
  // scaled to each source's width: 5 -> 2 px at 640x480, 5 px at 1296x972. 0 = off.
  int deghost_px = 5;
  double depth_edge_m = 0.04;        // depth jump that counts as a discontinuity
  // Source masks eroded by this many pixels of a 1296-wide image (scaled like deghost_px: 1 px at
  // 640x480; 0 = off): a source's rim pixels mix the actor with the database's own background,
  // which warped onto the target's rim shows as a halo. Sample actor, Boxing orbit: full +0.13 dB
  // and tDE 8.52 -> 8.37, best-frame +0.13 dB.
  int mask_erode_px = 2;
  // Surface check (an addition to the paper): a warped pixel is used only when the target's
  // surface point there (query mesh facet and barycentrics) is visible in the source (not hidden
  // behind nearer surface by more than `surface_depth_m`) and projects within `surface_px` (in
  // pixels of a 1296-wide image, scaled like deghost_px) of where the warp looks. Stops MLS
  // extrapolation from copying another side of a part (a face onto the back of a head).
  // surface_px 0 = off. Sample actor, Boxing_Toes test: +0.13 dB full, +0.15 dB best-frame.
  int surface_px = 10;
  double surface_depth_m = 0.03;
  int boundary_blend_px = 6;         // band where two connected parts' warps are blended
  int max_fill_cameras = 3;          // other cameras used to fill holes, nearest first (3: as good as 7
                                     // on the studio tests, the rest goes to F_static; 30% faster)
  // Full mode: the warps of the plan's first `alternates` alternates (the best candidates of other
  // database frames) combined with the match's body (a robust mean, see AverageAlternates in
  // synth.cc), and filling its holes before the other cameras (an addition to the paper: sources
  // of other frames err differently, so their mean is nearer the truth); in the alpha band they
  // vote on the match's alpha. On against off, full mode: 131_01 27.14 -> 27.65 dB, tDE 6.59 ->
  // 6.22; 05_02 26.53 -> 27.52, 2.35 -> 2.22; 02_07 25.50 -> 25.86, 4.38 -> 4.29; the sample actor
  // 25.87 -> 25.82 dB, but tDE 6.04 -> 5.93 and tOF 0.291 -> 0.268 (its small database has fewer
  // good candidates). 0 = off.
  int alternates = 2;
  bool color_adjust = true;          // colour transform of each filling camera
  bool temporal_blending = true;     // transition windows
  // Align the partner of a transition window to the frame with optical flow (OpenCV DIS) before
  // blending, as the paper does. Off: both are warps of the query mesh, aligned but for their
  // sources' tracking errors, and their blend averages those errors where the flow would adopt the
  // frame's (sample actor, full mode: 25.78 dB / SSIM 0.8425 / tDE 5.965 unaligned, 25.75 / 0.8414
  // / 5.989 aligned, 25.78 / 0.8424 / 5.981 without blending; 131_01: 27.54 / 6.320, 27.53 / 6.353,
  // 27.52 / 6.334).
  bool transition_flow = false;
  bool color_match_sequences = true; // new sequences matched to the previous target frame
  int color_match_frames = 10;       // frames over which that correction fades out
  bool head_source = true;           // head from the plan's head source (full mode)
  // The head source is used only when the target sees the face: when at least this share of the
  // target's head pixels show face facets, in [0, 1] (0 = always, the paper). Seen from behind, a
  // separate head source brings no face, only a seam (Boxing orbit: +0.07 dB, SSIM +0.004).
  double head_face_share = 0.2;
  bool poisson = true;               // F_static into the last holes with Poisson blending
  // F_static: per surface point, the first `static_vote` cameras (best first) that see it cleanly
  // vote, and the medoid of their colours is taken (1 = the best camera alone, as before; 3 on the
  // shared actor: static +0.12 dB on 131_01 and +0.13 dB on 02_07, SSIM +0.018; more voters are no
  // better), in 1..kMaxStaticVote.
  int static_vote = 3;
  // Relighting (an addition to the paper; lighting.h): every copied colour multiplied by the
  // studio lighting's irradiance at its surface point's normal in the target pose over that in the
  // source's pose, the lighting fitted on `lighting_frames` frames of every sequence of the
  // database (cached in DB/lighting.json); the filter compares its taps relit to the centre's pose.
  // Each gain is clamped to [1 / relight_max_gain, relight_max_gain].
  bool relight = true;
  int lighting_frames = 4;
  // The lighting fitted per body part, each part drawn toward the whole body's (lighting.h;
  // shared actor, full mode: 131_01 26.75 -> 26.91 dB, tDE 7.01 -> 6.92; 05_02 26.01 -> 26.15).
  bool lighting_per_part = true;
  double relight_max_gain = 2.0;
  // Alpha outside the query mesh's silhouette, within alpha_band_px: the warped source masks
  // where they extend beyond the source's own mesh (what the mesh lacks: hair, loose cloth), else
  // the mesh's partial coverage. A warped sample of the source's mesh there is surface the query
  // mesh places elsewhere; it gives the partly covered pixels colour, not alpha (sample actor,
  // Boxing orbit: full +0.36 dB and tDE 7.41 -> 7.00, best-frame +0.25 dB; shared actor, 131_01:
  // full +0.22 dB, best-frame +0.24 dB).
  // Inside, within alpha_band_inside_px, the warped masks (0 = the mesh's coverage inside, opaque
  // but for the silhouette's partly covered pixels; the paper's band straddles the silhouette, 3
  // and 3). Inside, the warped masks only fray the rim: a source mask pixel mixes actor and the
  // database's background, and holes in it let the backdrop through (sample actor, Boxing orbit,
  // with the filter's coverage-aware rim: full +0.45 dB and tDE 8.37 -> 7.50, best-frame +0.36 dB;
  // shared actor, 131_01: +0.37 dB, 9.86 -> 9.10).
  int alpha_band_px = 3;
  int alpha_band_inside_px = 0;
  int shadow_lights = 8;             // ground shadows: lights (0 = no shadows)
  double shadow_strength = 0.35;     // darkening of the background under a full shadow, [0, 1]
  // World direction toward the main light, y > 0 (default: the virtual studio's key light, so the
  // shadow agrees with how the database lit the actor), and the half-angle of the cone around it
  // over which the shadow lights spread (degrees, [0, 60]; a soft area light).
  Vec3d shadow_light_dir = Vec3d(0.55, 0.75, 0.60);
  double shadow_spread_deg = 2;   // wider spreads show the 8 lights as separate shadows
  // Height of the floor the ground shadows fall on, world metres (the studio's floor is at 0; a
  // segmented database's estimate is used by vbc synth when given none).
  double floor_y = 0;
  cv::Vec3b background_color = {118, 120, 122};  // BGR, when there is no background plate (vbc synth
                                                 // sets the database's: BackgroundColour)
  bool debug_layers = false;         // per-pixel source ids, holes, ignored source pixels
  // Decoded and rendered source views kept for reuse, in MiB (0 = none): a plan holds a database
  // frame over several target frames, fills from the same cameras and colour-matches runs with
  // views it has used, so about half of all source loads repeat one (sample actor, Boxing orbit:
  // 564 loads, 288 distinct views). A 640x480 view takes 4.4 MiB. Pixels do not depend on it.
  int source_cache_mb = 256;
  ColorFitOptions color_fit = DefaultSynthColorFit();
  // Full mode: each frame averaged along the query surface with its neighbours (an addition to the
  // paper; temporal_filter.h). radius 0 = off.
  TemporalFilterOptions temporal_filter;

  void Check() const;
  Json ToJson() const;
};

// A database frame-view named by a plan.
struct SourceRef {
  int sequence_id = -1, frame = -1, camera = -1;
  bool operator==(const SourceRef& o) const {
    return sequence_id == o.sequence_id && frame == o.frame && camera == o.camera;
  }
  bool operator<(const SourceRef& o) const {
    return std::tie(sequence_id, frame, camera) < std::tie(o.sequence_id, o.frame, o.camera);
  }
};

// What synthesis needs of one plan frame.
struct PlanFrame {
  int target = 0;
  bool sequence_to_sequence = false;
  int run_start = 0;                 // first target frame of this frame's sequence or hold
  SourceRef match;
  std::vector<SourceRef> others;     // other cameras of the match's frame, nearest first
  std::optional<SourceRef> head;
  std::optional<SourceRef> partner;  // transition window
  double partner_weight = 0;
  SourceRef best_frame;
  std::vector<SourceRef> best_frame_others;
  std::vector<SourceRef> alternates;  // other database frames' best candidates, best first
};

// Per-frame statistics (summary.json).
struct FrameSynthStats {
  int silhouette_pixels = 0;
  std::vector<std::pair<std::string, int>> filled_by;  // source label -> pixels it filled
  int static_pixels = 0;     // from F_static (Poisson)
  int static_edge_pixels = 0;  // partly covered pixels outside the silhouette from F_static
  int hole_pixels = 0;       // still empty after everything (left to the background)
  int ghost_pixels = 0;      // source pixels ignored by deghosting (match)
  int hidden_pixels = 0;     // match pixels rejected by the surface check
  int alternate_pixels = 0;  // body pixels averaged with at least one alternate
  bool blended = false;      // transition blending ran
  int filtered_pixels = 0;   // pixels the temporal filter averaged with neighbours
  std::map<std::string, double> stage_ms;
  Json color_fits = Json::array();
};

struct FrameSynthResult {
  cv::Mat bgr;    // CV_8UC3 composite over the background
  cv::Mat alpha;  // CV_8UC1, the actor's alpha
  FrameSynthStats stats;
  // Debug layers (options.debug_layers): CV_8UC3 source colours, CV_8UC1 holes, CV_8UC1 ignored.
  cv::Mat debug_sources, debug_holes, debug_ignored;
  // The query mesh's surface in this frame, kept when the temporal filter will need it.
  std::shared_ptr<const TargetSurface> surface;
  cv::Mat backdrop;  // CV_8UC3 background with the shadows, kept when the temporal filter will need it
};

class Synthesizer {
 public:
  // Loads what every frame shares: the plan's frames, the evaluated query, constraint vertices,
  // F_static. `plan` is the plan JSON (ReadPlanJson); the database must be the plan's (its
  // sequences and cameras are checked), `query` the plan's query. InputError otherwise.
  // `plan_source` names the plan file in errors.
  Synthesizer(const SynthOptions& options, const Database& database, const Actor& actor,
              const Json& plan, const QueryEvaluation& query, std::filesystem::path query_source,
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
  // (SynthOptions::source_cache_mb).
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

  struct Impl;

 private:

  SynthOptions options_;
  std::vector<PlanFrame> frames_;
  std::unique_ptr<Impl> impl_;
};

// Parses the frames of a plan JSON into PlanFrames; InputError naming `source` on malformed
// entries, unknown sequences or cameras of `database`.
std::vector<PlanFrame> ParsePlanFrames(const Json& plan, const Database& database,
                                       const std::string& source);

}  // namespace vbc
