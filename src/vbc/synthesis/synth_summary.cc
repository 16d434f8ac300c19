#include "vbc/synthesis/synth_summary.h"

#include <algorithm>
#include <map>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

// The colour fits of all frames (filling cameras and head, `--no-color-adjust`: none) in brief:
// how many were fitted, and the medians of their overlap RMS before and after the transform.
Json SummarizeColorFits(const std::vector<FrameSynthStats>& stats) {
  std::vector<double> before, after, pixels;
  int64_t skipped = 0;
  for (const FrameSynthStats& s : stats) {
    for (const Json& fit : s.color_fits) {
      if (!fit.value("fitted", false)) {
        ++skipped;
        continue;
      }
      before.push_back(fit.at("rms_before").get<double>());
      after.push_back(fit.at("rms_after").get<double>());
      pixels.push_back(fit.at("num_pixels").get<double>());
    }
  }
  auto median = [](std::vector<double> v) -> Json {
    if (v.empty()) return nullptr;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {{"fitted", before.size()},
          {"not_fitted", skipped},
          {"median_overlap_pixels", median(pixels)},
          {"median_rms_before", median(before)},
          {"median_rms_after", median(after)}};
}

}  // namespace

Json FrameStatsToJson(const FrameSynthStats& s) {
  return {{"silhouette_pixels", s.silhouette_pixels}, {"filled_by", s.filled_by},
          {"static_pixels", s.static_pixels},         {"static_edge_pixels", s.static_edge_pixels},
          {"hole_pixels", s.hole_pixels},             {"ghost_pixels", s.ghost_pixels},
          {"hidden_pixels", s.hidden_pixels},         {"alternate_pixels", s.alternate_pixels},
          {"blended", s.blended},                     {"filtered_pixels", s.filtered_pixels},
          {"stage_ms", s.stage_ms},                   {"color_fits", s.color_fits}};
}

FrameSynthStats FrameStatsFromJson(const Json& json, const std::string& source) {
  FrameSynthStats s;
  try {
    s.silhouette_pixels = json.at("silhouette_pixels").get<int>();
    s.filled_by = json.at("filled_by").get<std::vector<std::pair<std::string, int>>>();
    s.static_pixels = json.at("static_pixels").get<int>();
    s.static_edge_pixels = json.at("static_edge_pixels").get<int>();
    s.hole_pixels = json.at("hole_pixels").get<int>();
    s.ghost_pixels = json.at("ghost_pixels").get<int>();
    s.hidden_pixels = json.at("hidden_pixels").get<int>();
    s.alternate_pixels = json.at("alternate_pixels").get<int>();
    s.blended = json.at("blended").get<bool>();
    s.filtered_pixels = json.at("filtered_pixels").get<int>();
    s.stage_ms = json.at("stage_ms").get<std::map<std::string, double>>();
    s.color_fits = json.at("color_fits");
  } catch (const Json::exception& e) {
    throw InputError(source, "", std::string("not per-frame synthesis statistics: ") + e.what());
  }
  return s;
}

Json SummarizeFrameStats(const std::vector<FrameSynthStats>& stats) {
  Json summary;
  std::map<std::string, double> stage_ms;
  std::map<std::string, int64_t> filled;
  int64_t silhouette = 0, static_pixels = 0, static_edge = 0, holes = 0, ghosts = 0, hidden = 0, alternate_pixels = 0;
  int blended = 0, filtered = 0;
  for (const FrameSynthStats& s : stats) {
    filtered += s.filtered_pixels > 0;
    for (const auto& [k, v] : s.stage_ms) stage_ms[k] += v;
    for (const auto& [k, v] : s.filled_by) filled[k] += v;
    silhouette += s.silhouette_pixels;
    static_pixels += s.static_pixels;
    static_edge += s.static_edge_pixels;
    holes += s.hole_pixels;
    ghosts += s.ghost_pixels;
    hidden += s.hidden_pixels;
    blended += s.blended;
    alternate_pixels += s.alternate_pixels;
  }
  for (auto& [k, v] : stage_ms) v /= std::max<size_t>(1, stats.size());
  summary["stage_ms"] = stage_ms;  // per frame, summed over threads
  summary["holes"] = {{"silhouette_pixels", silhouette},
                      {"filled_by_source", filled},
                      {"static_pixels", static_pixels},
                      {"static_edge_pixels", static_edge},
                      {"unfilled_pixels", holes},
                      {"deghosted_source_pixels", ghosts},
                      {"surface_rejected_pixels", hidden},
                      {"alternate_pixels", alternate_pixels}};
  summary["color_fits"] = SummarizeColorFits(stats);
  summary["blended_frames"] = blended;
  summary["filtered_frames"] = filtered;  // temporal filter along the surface (full mode)
  summary["empty_frames"] = std::count_if(stats.begin(), stats.end(), [](const FrameSynthStats& s) { return s.silhouette_pixels == 0; });
  return summary;
}

}  // namespace vbc
