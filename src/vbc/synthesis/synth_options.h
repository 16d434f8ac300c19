// Options of warping-based synthesis (synth.h), one struct per stage, nested in SynthOptions.
// Pixel distances "of a 1296-wide image" are in pixels of the paper's 1296-pixel-wide cameras and
// are scaled to each source's width (DeghostRadius). What each default measured is in
// docs/results.md.
#pragma once

#include <filesystem>

#include <string>

#include <opencv2/core.hpp>

#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/mls.h"
#include "vbc/synthesis/temporal_filter.h"
#include "vbc/util/json_io.h"
#include "vbc/geometry/types.h"

namespace vbc {

enum class SynthMode { kFull, kStatic, kBestFrame };
std::string ToString(SynthMode mode);
SynthMode SynthModeFromString(const std::string& name);  // InputError lists the names

// Rigid MLS with alpha = 2 (more local than the paper's 1), grid 8.
inline MlsOptions DefaultSynthMls() {
  MlsOptions o;
  o.alpha = 2.0;
  return o;
}

// Colour fits of synthesis: the overlaps are rings around holes and the body under the head, whose
// colours span too little of colour space to pin down a full 3x3, so the ridge keeps A near the
// identity and the fit is mostly the offset.
inline ColorFitOptions DefaultSynthColorFit() {
  ColorFitOptions o;
  o.ridge_lambda = 1.0;
  return o;
}

// Most cameras that vote on an F_static colour (StaticOptions::vote).
constexpr int kMaxStaticVote = 8;

// Source views (source_views.h): a database frame-view prepared for warping.
struct SourceViewOptions {
  // Deghosting radius in pixels of a 1296-wide image (paper §6: 4 to 8): source pixels this close
  // to a depth or part-label discontinuity are not used. 5 -> 2 px at 640x480. 0 = off, 0..64.
  int deghost_px = 5;
  // Depth jump that counts as a discontinuity (deghosting, the target's occlusion edges), metres, > 0.
  double depth_edge_m = 0.04;
  // Source masks eroded by this many pixels of a 1296-wide image (1 px at 640x480; 0 = off,
  // 0..64): a source's rim pixels mix the actor with the database's own background, a halo when
  // warped onto the target's rim.
  int mask_erode_px = 2;
  // Decoded and rendered source views kept for reuse, MiB (0 = none, 0..1048576). A 640x480 view
  // takes 4.4 MiB. Pixels do not depend on it.
  int cache_mb = 256;
  void Check() const;
  Json ToJson() const;
};

// Per-part warp of a source into the target (part_warp.h).
struct WarpOptions {
  MlsOptions mls = DefaultSynthMls();
  int constraints_per_part = 96;  // well-spread constraint vertices per body part, >= 3
  // Surface check (an addition to the paper): a warped pixel is used only when the target's
  // surface point there is visible in the source (not behind nearer surface by more than
  // `surface_depth_m`, metres, > 0) and projects within `surface_px` pixels of a 1296-wide image
  // of where the warp looks (0 = off, 0..256). Stops MLS extrapolation from copying another side
  // of a part (a face onto the back of a head).
  int surface_px = 10;
  double surface_depth_m = 0.03;
  // Band where two connected parts' warps are blended, pixels, 0..64.
  int boundary_blend_px = 6;
  void Check() const;
  Json ToJson() const;
};

// The head from the plan's head source (head.h; full mode).
struct HeadOptions {
  bool enabled = true;  // off: the head is warped with the body
  // The head source is used only when at least this share of the target's head pixels show face
  // facets, [0, 1] (0 = always, the paper): seen from behind, a head source brings only a seam.
  double face_share = 0.2;
  void Check() const;
  Json ToJson() const;
};

// The body: the match, its alternates, then other cameras into the holes (body.h).
struct BodyOptions {
  // Full mode: the warps of the plan's first `alternates` alternates (other database frames' best
  // candidates) fused with the match's body (a robust mean, alternates.h) and filling its holes
  // before the other cameras (an addition to the paper); in the alpha band they vote on the
  // match's alpha. 0 = off, >= 0.
  int alternates = 2;
  int fill_cameras = 3;  // other cameras of the match's frame used to fill holes, nearest first, >= 0
  // Colour transform of each filling camera (and of the head) fitted on the overlap (paper §6).
  bool color_adjust = true;
  void Check() const;
  Json ToJson() const;
};

// F_static (static_texture.h): the query mesh textured from all cameras of the first database frame.
struct StaticOptions {
  // Per surface point, the first `vote` cameras (best first) that see it cleanly vote and the
  // medoid of their colours is taken (1 = the best camera alone), 1..kMaxStaticVote.
  int vote = 3;
  bool poisson = true;  // F_static into the last holes with Poisson blending (paper §6)
  void Check() const;
  Json ToJson() const;
};

// Temporal blending in transition windows (transition_blend.h; full mode, paper §6).
struct TransitionOptions {
  bool enabled = true;
  // Align the partner to the frame with optical flow (OpenCV DIS) before blending, as the paper
  // does. Off: both are warps of the query mesh, aligned but for their sources' tracking errors.
  bool flow = false;
  void Check() const;
  Json ToJson() const;
};

// Colour matching of a new sequence (or hold) to the previous target frame (color_match.h; full mode).
struct ColorMatchOptions {
  bool enabled = true;
  int frames = 10;  // frames over which the correction fades out, >= 1
  void Check() const;
  Json ToJson() const;
};

// Relighting (relighting.h, an addition to the paper): every copied colour multiplied by the
// studio lighting's irradiance at its surface point in the target pose over that in the source's
// pose; the lighting fitted on the database (database_lighting.h, cached in relight.cache_file).
struct RelightOptions {
  bool enabled = true;
  int lighting_frames = 4;  // frames of every database sequence the lighting is fitted on, 1..1000
  bool per_part = true;     // the lighting fitted per body part, drawn toward the whole body's
  double max_gain = 2.0;    // each gain clamped to [1 / max_gain, max_gain], [1, 16]
  // Where a fitted lighting is cached, and looked for after DB/lighting.json (database_lighting.h);
  // empty = nowhere. `vbc synth` sets lighting.json beside the plan, or DB/lighting.json when asked
  // (--cache-lighting).
  std::filesystem::path cache_file;
  void Check() const;
  Json ToJson() const;
};

// Alpha around the silhouette (compositing.h).
struct AlphaOptions {
  // Within `band_px` outside the query mesh's silhouette: the warped source masks where they
  // extend beyond the source's own mesh (what the mesh lacks: hair, loose cloth), else the mesh's
  // partial coverage; 0..32 (0 = coverage only).
  int band_px = 3;
  // Within `band_inside_px` inside it, the warped masks; 0..32 (0 = the mesh's coverage inside;
  // the paper's band straddles the silhouette, 3 and 3).
  int band_inside_px = 0;
  void Check() const;
  Json ToJson() const;
};

// Soft ground shadows of the query mesh (ground_shadows.h, paper §6: 8 lights).
struct ShadowOptions {
  int lights = 8;           // lights of the shadows, 0..64 (0 = no shadows)
  double strength = 0.35;   // darkening of the background under a full shadow, [0, 1]
  // Half-angle of the cone around the main light over which the lights spread, degrees, [0, 60]
  // (a soft area light; wider spreads show the lights as separate shadows).
  double spread_deg = 2;
  void Check() const;
  Json ToJson() const;
};

// What synthesis knows of the scene: estimated from the database or given by the user
// (DESIGN.md §10), never assumed from the virtual studio in code.
struct SceneOptions {
  // World direction toward the main light, y > 0.1 of its length (the relighting's fit and the
  // ground shadows; default: the virtual studio's key light).
  Vec3d light_dir = Vec3d(0.55, 0.75, 0.60);
  // Height of the floor the ground shadows fall on, world metres (the studio's floor is at 0).
  double floor_y = 0;
  // BGR when there is no background plate (vbc synth sets the database's: BackgroundColour).
  cv::Vec3b background_color = {118, 120, 122};
  void Check() const;
  Json ToJson() const;
};

struct SynthOptions {
  SynthMode mode = SynthMode::kFull;
  SourceViewOptions sources;
  WarpOptions warp;
  HeadOptions head;
  BodyOptions body;
  StaticOptions f_static;
  TransitionOptions transition;
  ColorMatchOptions color_match;
  RelightOptions relight;
  AlphaOptions alpha;
  ShadowOptions shadows;
  SceneOptions scene;
  // Colour fits of the filling cameras, the head and the colour matching of runs.
  ColorFitOptions color_fit = DefaultSynthColorFit();
  // Full mode: each frame averaged along the query surface with its neighbours (an addition to the
  // paper; temporal_filter.h). radius 0 = off.
  TemporalFilterOptions temporal_filter;
  bool debug_layers = false;  // per-pixel source ids, holes, ignored source pixels

  // InputError naming the field (e.g. "sources.deghost_px"), its value and the broken rule.
  void Check() const;
  Json ToJson() const;
};

}  // namespace vbc
