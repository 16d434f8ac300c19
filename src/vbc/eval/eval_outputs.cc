#include "vbc/eval/eval_outputs.h"

#include "vbc/util/output_folder.h"

#include <fmt/format.h>

#include <cmath>

namespace vbc {
namespace {

std::string CsvNumber(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }

Json JsonNumber(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

// Means under their keys, min and max under "min" and "max".
void AddStats(const std::vector<std::pair<const char*, const MetricStats*>>& stats, Json* j) {
  for (const auto& [key, s] : stats) {
    (*j)[key] = JsonNumber(s->mean);
    (*j)["min"][key] = JsonNumber(s->min);
    (*j)["max"][key] = JsonNumber(s->max);
  }
}

std::string StatsText(const MetricStats& s, int decimals) {
  if (s.count == 0) return "-";
  return fmt::format("{:.{}f} ({:.{}f}-{:.{}f})", s.mean, decimals, s.min, decimals, s.max,
                     decimals);
}

}  // namespace

std::string PerFrameCsv(const ModeSummary& mode) {
  std::string csv = "frame,psnr,ssim,tof,tde,detail_ratio,flip,head_psnr,head_ssim,head_detail_ratio\n";
  for (size_t t = 0; t < mode.frames.size(); ++t) {
    const FrameMetrics& f = mode.frames[t];
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", t, CsvNumber(f.psnr), CsvNumber(f.ssim),
                       CsvNumber(f.tof), CsvNumber(f.tde), CsvNumber(f.detail_ratio),
                       CsvNumber(f.flip), CsvNumber(f.head.psnr), CsvNumber(f.head.ssim),
                       CsvNumber(f.head.detail_ratio));
  }
  return csv;
}

cv::Mat MetricsPlot(const PlotOptions& options, double psnr_cap_db, const EvalSummary& summary) {
  struct Metric {
    const char* title;
    double (*value)(const FrameMetrics&);
    bool capped;
  };
  const Metric metrics[] = {
      {"PSNR [dB]", [](const FrameMetrics& f) { return f.psnr; }, true},
      {"SSIM", [](const FrameMetrics& f) { return f.ssim; }, false},
      {"tOF [px]", [](const FrameMetrics& f) { return f.tof; }, false},
      {"tDE [8-bit]", [](const FrameMetrics& f) { return f.tde; }, false},
      {"detail ratio (1 = as sharp as the truth)", [](const FrameMetrics& f) { return f.detail_ratio; }, false},
      {"FLIP (lower is better)", [](const FrameMetrics& f) { return f.flip; }, false}};
  std::vector<PlotPanel> panels;
  for (const Metric& metric : metrics) {
    PlotPanel panel{metric.title, {}};
    // Capped PSNRs (identical frames) would squash the other curves.
    if (metric.capped) panel.y_ceiling = psnr_cap_db;
    for (const ModeSummary& mode : summary.modes) {
      PlotSeries series{mode.name, {}};
      for (const FrameMetrics& f : mode.frames) series.values.push_back(metric.value(f));
      panel.series.push_back(std::move(series));
    }
    panels.push_back(std::move(panel));
  }
  return PlotCurves(options, panels);
}

Json EvalSummaryJson(const EvalOptions& options, const EvalSummary& summary) {
  Json j;
  j[kWrittenByKey] = "vbc eval";
  j["frames"] = summary.frames;
  j["width"] = summary.width;
  j["height"] = summary.height;
  // Absolute, so that `vbc report` finds them from any folder (a relative one would resolve
  // against this file's folder).
  j["truth"] = std::filesystem::absolute(summary.truth_folder).lexically_normal().string();
  j["head_masks"] = summary.head_masks;
  j["seconds"] = summary.seconds;
  const MetricsOptions& m = options.metrics;
  j["options"] = {{"region_dilation_px", m.region_dilation_px},
                  {"psnr_cap_db", m.psnr_cap_db},
                  {"ssim_channels", ToString(m.ssim_channels)},
                  {"ssim_window", m.ssim_window},
                  {"ssim_sigma", m.ssim_sigma},
                  {"flow_preset", ToString(m.flow_preset)},
                  {"zone_rim_px", m.zone_rim_px},
                  {"detail_blur_sigma_px", options.detail.blur_sigma_px},
                  {"detail_erosion_px", options.detail.erosion_px},
                  {"flip_pixels_per_degree", options.flip.pixels_per_degree},
                  {"flip_qc", options.flip.qc},
                  {"flip_pc", options.flip.pc},
                  {"flip_pt", options.flip.pt},
                  {"flip_qf", options.flip.qf},
                  {"flip_feature_width_deg", options.flip.feature_width_deg}};
  j["modes"] = Json::object();
  for (const ModeSummary& mode : summary.modes) {
    Json jm;
    jm["result"] = std::filesystem::absolute(mode.result_folder).lexically_normal().string();
    AddStats({{"psnr", &mode.psnr}, {"ssim", &mode.ssim}, {"tof", &mode.tof}, {"tde", &mode.tde},
              {"detail_ratio", &mode.detail_ratio}, {"flip", &mode.flip}},
             &jm);
    Json head;
    AddStats({{"psnr", &mode.head_psnr}, {"ssim", &mode.head_ssim},
              {"detail_ratio", &mode.head_detail_ratio}},
             &head);
    head["frames"] = mode.head_psnr.count;
    jm["head"] = head;
    for (int z = 0; z < kNumTdeZones; ++z) {
      jm["tde_zones"][ToString(static_cast<TdeZone>(z))] = {{"tde", JsonNumber(mode.tde_zone[z].mean)},
                                                             {"share", JsonNumber(mode.tde_zone_share[z].mean)}};
    }
    jm["psnr_capped_frames"] = mode.psnr_capped_frames;
    jm["empty_region_frames"] = mode.empty_region_frames;
    j["modes"][mode.name] = jm;
  }
  return j;
}

std::string EvalSummaryText(const EvalSummary& summary) {
  std::string text = fmt::format("eval: {} frames of {}x{}, truth {}, {:.1f} s\n", summary.frames,
                                 summary.width, summary.height, summary.truth_folder.string(),
                                 summary.seconds);
  size_t width = 4;
  for (const ModeSummary& mode : summary.modes) width = std::max(width, mode.name.size());
  text += fmt::format("  {:<{}}  {:<24} {:<24} {:<24} {:<24} {:<24} {}\n", "mode", width,
                      "PSNR dB mean (min-max)", "SSIM", "detail ratio", "FLIP", "tOF px", "tDE 8-bit");
  for (const ModeSummary& mode : summary.modes) {
    text += fmt::format("  {:<{}}  {:<24} {:<24} {:<24} {:<24} {:<24} {}\n", mode.name, width,
                        StatsText(mode.psnr, 2), StatsText(mode.ssim, 4),
                        StatsText(mode.detail_ratio, 3), StatsText(mode.flip, 4),
                        StatsText(mode.tof, 3), StatsText(mode.tde, 3));
    if (mode.head_psnr.count > 0) {
      text += fmt::format("  {:<{}}  head ({} frames): PSNR {}, SSIM {}, detail ratio {}\n", "", width,
                          mode.head_psnr.count, StatsText(mode.head_psnr, 2),
                          StatsText(mode.head_ssim, 4), StatsText(mode.head_detail_ratio, 3));
    }
    if (mode.tde.count > 0) {
      std::string zones;
      for (int z = 0; z < kNumTdeZones; ++z) {
        zones += fmt::format("{}{} {:.2f} ({:.0f}%)", z ? ", " : "", ToString(static_cast<TdeZone>(z)),
                             mode.tde_zone[z].mean, 100 * mode.tde_zone_share[z].mean);
      }
      text += fmt::format("  {:<{}}  tDE by zone (share of pixels): {}\n", "", width, zones);
    }
    if (mode.psnr_capped_frames > 0) {
      text += fmt::format("  {:<{}}  ({} frames identical to the truth: PSNR capped)\n", "", width,
                          mode.psnr_capped_frames);
    }
    if (mode.empty_region_frames > 0) {
      text += fmt::format("  {:<{}}  ({} frames with an empty actor region skipped)\n", "", width,
                          mode.empty_region_frames);
    }
  }
  text += fmt::format("wrote {}\n", summary.out_dir.string());
  return text;
}

}  // namespace vbc
