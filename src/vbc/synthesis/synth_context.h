// What the stages of synthesis (synth.h) share: the context every frame reads (the database, the
// actor, the options, the source views, the relighting), the target view of one frame and the
// canvas its stages paint on. Internal to the synthesis library.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/synthesis/color_transfer.h"
#include "vbc/synthesis/mesh_view.h"
#include "vbc/synthesis/plan_frames.h"
#include "vbc/synthesis/relighting.h"
#include "vbc/synthesis/shadow_caster.h"
#include "vbc/synthesis/source_views.h"
#include "vbc/synthesis/synth_options.h"
#include "vbc/synthesis/synth_result.h"
#include "vbc/util/json_io.h"

namespace vbc::synthesis {

class StaticTexture;  // static_texture.h

// Shared by all frames; immutable once the Synthesizer is built (the source views' cache is
// thread-safe).
struct SynthContext {
  const Database* database = nullptr;
  const Actor* actor = nullptr;
  SynthOptions options;
  const std::vector<PlanFrame>* frames = nullptr;
  std::vector<QueryFrame> query_frames;
  std::vector<Camera> cameras;                 // the database's
  std::vector<std::vector<int>> constraints;   // constraint vertices per part
  std::vector<uint8_t> is_face_facet;          // per facet: in actor->face_faces
  ConnectedParts connected{};
  // Faces of the actor's closed surfaces, whose back faces every view culls (ClosedSurfaceFaces;
  // about a third less rasterization). Exact in exact arithmetic; in practice a nearly edge-on
  // face at a silhouette may snap to the other side.
  std::vector<uint8_t> closed_faces;
  ShadowCaster shadow_caster;
  Relighter relighter;
  std::unique_ptr<SourceViews> sources;
  std::unique_ptr<const StaticTexture> f_static;
  // Colour matching of runs, cached by run start (deterministic: depends on the plan only).
  mutable std::mutex run_color_mutex;
  mutable std::map<int, ColorTransform> run_color;

  SynthContext();
  ~SynthContext();
};

// The query mesh in the target camera, and what the warps derive from it.
struct TargetView {
  MeshView view;       // supersampled: coverage, barycentrics; irradiance when relighting
  cv::Mat silhouette;  // CV_8UC1, 255 where the query mesh covers the pixel centre
  cv::Mat coverage;    // CV_8UC1
  cv::Mat ext_label;   // CV_8UC1, labels extended alpha.band_px outside the silhouette
  cv::Mat band_other;  // CV_8UC1, the connected part across the nearest part boundary, or 255
  cv::Mat band_dist;   // CV_32F, distance to that boundary (pixels)
  cv::Rect box;        // bounding box of the labelled pixels (ext_label != kNone)
  std::vector<Vec2d> vertex_pixel;
  std::vector<uint8_t> vertex_visible;
};

// A source view warped into the target (part_warp.h).
struct WarpOut {
  cv::Mat bgr;    // CV_8UC3
  cv::Mat valid;  // CV_8UC1
  cv::Mat alpha;  // CV_8UC1, the warped source mask
  cv::Mat ghost;  // CV_8UC1, target pixels whose source pixel was ignored (deghosting)
  int ghost_pixels = 0;
  int hidden_pixels = 0;  // target pixels rejected by the surface check
};

// What the stages of one frame paint: colours, which pixels have one, their alpha.
struct FrameCanvas {
  cv::Mat acc;         // CV_8UC3 the actor's colours
  cv::Mat valid;       // CV_8UC1 255 = acc has a colour
  cv::Mat alpha_warp;  // CV_8UC1 alpha of warped pixels (the warped source masks; else the coverage)
  cv::Mat want;        // CV_8UC1 the pixels warps may fill (ext_label != kNone)
  cv::Mat ghost_mask;  // CV_8UC1 target pixels whose match pixel deghosting ignored
  cv::Mat debug_sources;  // CV_8UC3 per pixel the colour of its source (debug layers), or empty
  FrameSynthStats stats;
};

// One target frame as its stages (synth.cc) build it.
struct FrameState {
  int t = 0;
  const PlanFrame* plan = nullptr;
  cv::Mat background;  // CV_8UC3 of the target's size
  TargetView tv;
  FrameCanvas canvas;
  // The body's sources: full mode the plan's match and its other cameras, best-frame mode the
  // best-visibility frame and its nearest cameras.
  SourceRef match;
  std::vector<SourceRef> others;
  WarpOut match_warp;               // the match over canvas.want (the head's colour fit and the body)
  std::vector<WarpOut> alternates;  // full mode: the alternates over canvas.want
  bool keep_filter_inputs = false;  // the temporal filter will need the surface and the backdrop
  FrameSynthResult result;
};

}  // namespace vbc::synthesis
