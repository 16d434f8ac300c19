// What synthesis returns per target frame (synth.h): the composite, its alpha, statistics.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/synthesis/temporal_filter.h"
#include "vbc/util/json_io.h"

namespace vbc {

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

}  // namespace vbc
