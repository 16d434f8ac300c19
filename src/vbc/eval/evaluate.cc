#include "vbc/eval/evaluate.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "vbc/eval/frame_sequence.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool IsValidModeName(const std::string& name) {
  if (name.empty()) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

// The frame t of the truth and of every mode, with its actor regions (one per mode).
struct FrameSet {
  EvalFrame truth;
  std::vector<EvalFrame> modes;
  std::vector<cv::Mat> regions;
};

FrameSet LoadFrameSet(const MetricsOptions& options, const FrameSequence& truth,
                      const std::vector<FrameSequence>& modes, int t) {
  FrameSet set;
  set.truth = LoadFrame(truth, t);
  for (const FrameSequence& mode : modes) {
    set.modes.push_back(LoadFrame(mode, t));
    set.regions.push_back(ActorRegion(options, set.modes.back().mask, set.truth.mask));
  }
  return set;
}

// Metrics of frame t (PSNR, SSIM) of one mode.
void FrameMetricsOf(const MetricsOptions& options, const EvalFrame& result, const EvalFrame& truth,
                    const cv::Mat& region, FrameMetrics* metrics) {
  metrics->region_pixels = RegionPixelCount(region);
  if (metrics->region_pixels == 0) {
    metrics->psnr = metrics->ssim = kNaN;
    return;
  }
  const PsnrValue psnr = ComputePsnr(options, result.bgr, truth.bgr, region);
  metrics->psnr = psnr.db;
  metrics->psnr_capped = psnr.capped;
  metrics->ssim = ComputeSsim(options, result.bgr, truth.bgr, region);
}

// Temporal metrics of the pair (t, t+1) of every mode; the truth's flow is computed once.
void PairMetricsOf(const MetricsOptions& options, const FrameSet& now, const FrameSet& next,
                   std::vector<FrameMetrics*> metrics) {
  cv::Mat truth_flow;
  for (size_t m = 0; m < metrics.size(); ++m) {
    const cv::Mat region = now.regions[m] | next.regions[m];
    if (RegionPixelCount(region) == 0) {
      metrics[m]->tof = metrics[m]->tde = kNaN;
      metrics[m]->tde_zones = TdeZones::Undefined();
      continue;
    }
    if (truth_flow.empty()) truth_flow = ComputeFlow(options, now.truth.bgr, next.truth.bgr);
    const cv::Mat result_flow = ComputeFlow(options, now.modes[m].bgr, next.modes[m].bgr);
    metrics[m]->tof = ComputeTofFromFlows(result_flow, truth_flow, region);
    metrics[m]->tde =
        ComputeTde(now.modes[m].bgr, next.modes[m].bgr, now.truth.bgr, next.truth.bgr, region);
    metrics[m]->tde_zones = ComputeTdeZones(options, now.modes[m].bgr, next.modes[m].bgr, now.truth.bgr,
                                            next.truth.bgr, now.truth.mask, next.truth.mask, region);
  }
}

std::string CsvNumber(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }

std::string PerFrameCsv(const ModeSummary& mode) {
  std::string csv = "frame,psnr,ssim,tof,tde\n";
  for (size_t t = 0; t < mode.frames.size(); ++t) {
    const FrameMetrics& f = mode.frames[t];
    csv += fmt::format("{},{},{},{},{}\n", t, CsvNumber(f.psnr), CsvNumber(f.ssim),
                       CsvNumber(f.tof), CsvNumber(f.tde));
  }
  return csv;
}

Json JsonNumber(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

cv::Mat MetricsPlot(const PlotOptions& options, double psnr_cap_db, const EvalSummary& summary) {
  struct Metric {
    const char* title;
    double FrameMetrics::*field;
  };
  const Metric metrics[] = {{"PSNR [dB]", &FrameMetrics::psnr},
                            {"SSIM", &FrameMetrics::ssim},
                            {"tOF [px]", &FrameMetrics::tof},
                            {"tDE [8-bit]", &FrameMetrics::tde}};
  std::vector<PlotPanel> panels;
  for (const Metric& metric : metrics) {
    PlotPanel panel{metric.title, {}};
    // Capped PSNRs (identical frames) would squash the other curves.
    if (metric.field == &FrameMetrics::psnr) panel.y_ceiling = psnr_cap_db;
    for (const ModeSummary& mode : summary.modes) {
      PlotSeries series{mode.name, {}};
      for (const FrameMetrics& f : mode.frames) series.values.push_back(f.*metric.field);
      panel.series.push_back(std::move(series));
    }
    panels.push_back(std::move(panel));
  }
  return PlotCurves(options, panels);
}

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path.string(), "", "cannot encode PNG");
  WriteBytesAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                               bytes.size()));
}

std::string StatsText(const MetricStats& s, int decimals) {
  if (s.count == 0) return "-";
  return fmt::format("{:.{}f} ({:.{}f}-{:.{}f})", s.mean, decimals, s.min, decimals, s.max,
                     decimals);
}

}  // namespace

void EvalOptions::Check() const {
  metrics.Check();
  plot.Check();
}

MetricStats ComputeStats(const std::vector<double>& values) {
  MetricStats stats;
  double sum = 0;
  stats.min = std::numeric_limits<double>::infinity();
  stats.max = -stats.min;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v;
    stats.min = std::min(stats.min, v);
    stats.max = std::max(stats.max, v);
    ++stats.count;
  }
  if (stats.count == 0) return {kNaN, kNaN, kNaN, 0};
  stats.mean = sum / stats.count;
  return stats;
}

EvalSummary Evaluate(const EvalOptions& options,
                     const std::vector<std::pair<std::string, fs::path>>& results,
                     const fs::path& truth, const fs::path& out_dir) {
  options.Check();
  Timer timer;
  if (results.empty()) VBC_THROW_INPUT("no result to evaluate (give at least one --result)");
  std::set<std::string> names;
  for (const auto& [name, folder] : results) {
    if (!IsValidModeName(name)) {
      VBC_THROW_INPUT("result '{}' ({}): mode names are letters, digits, '_', '-' and '.'", name,
                      folder.string());
    }
    if (!names.insert(name).second) VBC_THROW_INPUT("result name '{}' is given twice", name);
  }

  // Open every sequence; all must match the truth in frame count and size.
  const FrameSequence truth_sequence = OpenFrameSequence(truth);
  std::vector<FrameSequence> sequences;
  for (const auto& [name, folder] : results) {
    sequences.push_back(OpenFrameSequence(folder));
    CheckSequencesMatch(sequences.back(), truth_sequence);
  }
  const int n = truth_sequence.num_frames();
  EvalSummary summary;
  summary.frames = n;
  summary.width = truth_sequence.size.width;
  summary.height = truth_sequence.size.height;
  summary.truth_folder = truth;
  summary.out_dir = out_dir;
  for (size_t m = 0; m < results.size(); ++m) {
    ModeSummary mode;
    mode.name = results[m].first;
    mode.result_folder = results[m].second;
    mode.frames.resize(n);
    summary.modes.push_back(std::move(mode));
  }

  // Per-frame metrics, parallel over chunks of consecutive frames: each chunk keeps frame t
  // decoded while it loads t+1, so only a chunk's last pair decodes a frame twice. Every value
  // depends on its frame(s) only, hence the results do not depend on the chunking.
  ProgressBar progress("eval", n, options.progress);
  const int chunks = std::min(n, std::max(1, 4 * tbb::this_task_arena::max_concurrency()));
  ParallelFor(chunks, [&](int64_t chunk) {
    const int begin = static_cast<int>(chunk * n / chunks);
    const int end = static_cast<int>((chunk + 1) * n / chunks);
    FrameSet now = LoadFrameSet(options.metrics, truth_sequence, sequences, begin);
    for (int t = begin; t < end; ++t) {
      std::vector<FrameMetrics*> metrics;
      for (size_t m = 0; m < sequences.size(); ++m) {
        FrameMetrics* f = &summary.modes[m].frames[t];
        FrameMetricsOf(options.metrics, now.modes[m], now.truth, now.regions[m], f);
        metrics.push_back(f);
      }
      if (t + 1 < n) {
        FrameSet next = LoadFrameSet(options.metrics, truth_sequence, sequences, t + 1);
        PairMetricsOf(options.metrics, now, next, metrics);
        now = std::move(next);
      } else {
        for (FrameMetrics* f : metrics) {
          f->tof = f->tde = kNaN;
          f->tde_zones = TdeZones::Undefined();
        }
      }
      progress.Advance();
    }
  });
  progress.Finish();

  // Statistics per mode.
  for (ModeSummary& mode : summary.modes) {
    std::vector<double> psnr, ssim, tof, tde;
    for (const FrameMetrics& f : mode.frames) {
      psnr.push_back(f.psnr), ssim.push_back(f.ssim), tof.push_back(f.tof), tde.push_back(f.tde);
      mode.psnr_capped_frames += f.psnr_capped;
      mode.empty_region_frames += f.region_pixels == 0;
    }
    mode.psnr = ComputeStats(psnr), mode.ssim = ComputeStats(ssim);
    mode.tof = ComputeStats(tof), mode.tde = ComputeStats(tde);
    for (int z = 0; z < kNumTdeZones; ++z) {
      std::vector<double> part, share;
      for (const FrameMetrics& f : mode.frames) part.push_back(f.tde_zones.tde[z]), share.push_back(f.tde_zones.share[z]);
      mode.tde_zone[z] = ComputeStats(part), mode.tde_zone_share[z] = ComputeStats(share);
    }
    if (mode.empty_region_frames > 0) {
      VBC_LOG_WARN("eval: mode '{}': {} frames with an empty actor region were skipped", mode.name,
                   mode.empty_region_frames);
    }
  }

  // Outputs.
  for (const ModeSummary& mode : summary.modes) {
    const fs::path csv = out_dir / fmt::format("per_frame_{}.csv", mode.name);
    WriteBytesAtomically(csv, PerFrameCsv(mode));
    summary.files.push_back(csv);
  }
  const fs::path plot = out_dir / "metrics.png";
  WritePng(plot, MetricsPlot(options.plot, options.metrics.psnr_cap_db, summary));
  summary.files.push_back(plot);
  const fs::path json = out_dir / "summary.json";
  summary.files.push_back(json);
  summary.seconds = timer.ElapsedSeconds();
  WriteJsonFile(json, EvalSummaryJson(options, summary));
  return summary;
}

Json EvalSummaryJson(const EvalOptions& options, const EvalSummary& summary) {
  Json j;
  j["frames"] = summary.frames;
  j["width"] = summary.width;
  j["height"] = summary.height;
  j["truth"] = summary.truth_folder.string();
  j["seconds"] = summary.seconds;
  const MetricsOptions& m = options.metrics;
  j["options"] = {{"region_dilation_px", m.region_dilation_px},
                  {"psnr_cap_db", m.psnr_cap_db},
                  {"ssim_channels", ToString(m.ssim_channels)},
                  {"ssim_window", m.ssim_window},
                  {"ssim_sigma", m.ssim_sigma},
                  {"flow_preset", ToString(m.flow_preset)},
                  {"zone_rim_px", m.zone_rim_px}};
  j["modes"] = Json::object();
  for (const ModeSummary& mode : summary.modes) {
    Json jm;
    jm["result"] = mode.result_folder.string();
    const std::pair<const char*, const MetricStats*> stats[] = {
        {"psnr", &mode.psnr}, {"ssim", &mode.ssim}, {"tof", &mode.tof}, {"tde", &mode.tde}};
    for (const auto& [key, s] : stats) {
      jm[key] = JsonNumber(s->mean);
      jm["min"][key] = JsonNumber(s->min);
      jm["max"][key] = JsonNumber(s->max);
    }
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

std::pair<std::string, fs::path> ParseResultSpec(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq != std::string::npos) {
    const std::string name = spec.substr(0, eq), path = spec.substr(eq + 1);
    if (name.empty()) VBC_THROW_INPUT("--result '{}': empty name before '='", spec);
    if (IsValidModeName(name)) {
      if (path.empty()) VBC_THROW_INPUT("--result '{}': empty folder after '='", spec);
      return {name, path};
    }
    // Not a name: the '=' belongs to the path.
  }
  if (spec.empty()) VBC_THROW_INPUT("--result: empty folder");
  fs::path folder(spec);
  fs::path base = folder.lexically_normal().filename();
  if (base.empty()) base = folder.lexically_normal().parent_path().filename();
  std::string name = base.string();
  for (char& c : name) {
    if (!IsValidModeName(std::string(1, c))) c = '_';
  }
  if (name.empty() || name == "." || name == "..") name = "result";
  return {name, folder};
}

EvalSummary RunEvalCommand(const EvalOptions& options, const std::vector<std::string>& result_specs,
                           const std::string& truth, const std::string& out_dir) {
  if (result_specs.empty()) VBC_THROW_INPUT("no result to evaluate (give at least one --result)");
  if (truth.empty()) VBC_THROW_INPUT("--truth: empty folder");
  if (out_dir.empty()) VBC_THROW_INPUT("-o: empty output folder");
  std::vector<std::pair<std::string, fs::path>> results;
  for (const std::string& spec : result_specs) results.push_back(ParseResultSpec(spec));
  return Evaluate(options, results, truth, out_dir);
}

std::string EvalSummaryText(const EvalSummary& summary) {
  std::string text = fmt::format("eval: {} frames of {}x{}, truth {}, {:.1f} s\n", summary.frames,
                                 summary.width, summary.height, summary.truth_folder.string(),
                                 summary.seconds);
  size_t width = 4;
  for (const ModeSummary& mode : summary.modes) width = std::max(width, mode.name.size());
  text += fmt::format("  {:<{}}  {:<24} {:<24} {:<24} {}\n", "mode", width,
                      "PSNR dB mean (min-max)", "SSIM", "tOF px", "tDE 8-bit");
  for (const ModeSummary& mode : summary.modes) {
    text += fmt::format("  {:<{}}  {:<24} {:<24} {:<24} {}\n", mode.name, width,
                        StatsText(mode.psnr, 2), StatsText(mode.ssim, 4), StatsText(mode.tof, 3),
                        StatsText(mode.tde, 3));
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
