#include "vbc/eval/evaluate.h"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "vbc/eval/eval_outputs.h"
#include "vbc/eval/frame_sequence.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/output_folder.h"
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

// The frame t of the truth and of every mode, with its actor regions (one per mode) and the
// truth's detail and head regions and detail (the same for every mode).
struct FrameSet {
  EvalFrame truth;
  std::vector<EvalFrame> modes;
  std::vector<cv::Mat> regions;
  cv::Mat detail_region;       // the truth's eroded mask
  cv::Mat head_region;         // the truth's head pixels; empty without head_masks/
  cv::Mat head_detail_region;  // head pixels inside detail_region
  double truth_detail = kNaN, truth_head_detail = kNaN;
};

FrameSet LoadFrameSet(const EvalOptions& options, const FrameSequence& truth,
                      const std::vector<FrameSequence>& modes, int t) {
  FrameSet set;
  set.truth = LoadFrame(truth, t);
  for (const FrameSequence& mode : modes) {
    set.modes.push_back(LoadFrame(mode, t));
    set.regions.push_back(ActorRegion(options.metrics, set.modes.back().mask, set.truth.mask));
  }
  set.detail_region = DetailRegion(options.detail, set.truth.mask);
  set.truth_detail = MeanDetail(options.detail, set.truth.bgr, set.detail_region);
  if (!set.truth.head_mask.empty()) {
    set.head_region = set.truth.head_mask;
    set.head_detail_region = set.head_region & set.detail_region;
    set.truth_head_detail = MeanDetail(options.detail, set.truth.bgr, set.head_detail_region);
  }
  return set;
}

// Result's detail over the truth's (known) detail on the same region.
double DetailRatioOf(const DetailOptions& options, const cv::Mat& result, const cv::Mat& region,
                     double truth_detail) {
  if (!(truth_detail > 0)) return kNaN;
  return MeanDetail(options, result, region) / truth_detail;
}

// Metrics of frame t of mode m: PSNR, SSIM, ꟻLIP, detail ratio, head.
void FrameMetricsOf(const EvalOptions& options, const FrameSet& set, size_t m, FrameMetrics* metrics) {
  const cv::Mat& result = set.modes[m].bgr;
  const cv::Mat& truth = set.truth.bgr;
  const cv::Mat& region = set.regions[m];
  metrics->region_pixels = RegionPixelCount(region);
  metrics->head.pixels = set.head_region.empty() ? 0 : RegionPixelCount(set.head_region);
  if (metrics->region_pixels == 0) {
    metrics->psnr = metrics->ssim = metrics->flip = metrics->detail_ratio = kNaN;
    metrics->head = {kNaN, kNaN, kNaN, 0};
    return;
  }
  const PsnrValue psnr = ComputePsnr(options.metrics, result, truth, region);
  metrics->psnr = psnr.db;
  metrics->psnr_capped = psnr.capped;
  metrics->flip = ComputeFlip(options.flip, result, truth, region);
  metrics->detail_ratio = DetailRatioOf(options.detail, result, set.detail_region, set.truth_detail);
  if (metrics->head.pixels == 0) {
    metrics->ssim = ComputeSsim(options.metrics, result, truth, region);
    metrics->head.psnr = metrics->head.ssim = metrics->head.detail_ratio = kNaN;
    return;
  }
  // One SSIM map for the actor region and the head.
  const std::vector<double> ssim =
      ComputeSsimOverRegions(options.metrics, result, truth, {region, set.head_region});
  metrics->ssim = ssim[0];
  metrics->head.ssim = ssim[1];
  metrics->head.psnr = ComputePsnr(options.metrics, result, truth, set.head_region).db;
  metrics->head.detail_ratio =
      DetailRatioOf(options.detail, result, set.head_detail_region, set.truth_head_detail);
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

void WritePng(const fs::path& path, const cv::Mat& image) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path.string(), "", "cannot encode PNG");
  WriteBytesAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                                               bytes.size()));
}

}  // namespace

void EvalOptions::Check() const {
  metrics.Check();
  detail.Check();
  flip.Check();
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
  // The output: never one of the folders read, nor another command's result.
  std::vector<fs::path> inputs = {truth};
  for (const auto& [name, folder] : results) inputs.push_back(folder);
  CheckOutsideInputs(out_dir, inputs);
  if (const std::string by = ResultWrittenBy(out_dir); !by.empty() && by != "vbc eval")
    throw InputError(out_dir.string(), "",
                     fmt::format("holds a result of {} (summary.json), not of vbc eval: choose another output folder",
                                 by == "unknown" ? "another program" : by));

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
  summary.head_masks = !truth_sequence.head_mask_files.empty();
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
    FrameSet now = LoadFrameSet(options, truth_sequence, sequences, begin);
    for (int t = begin; t < end; ++t) {
      std::vector<FrameMetrics*> metrics;
      for (size_t m = 0; m < sequences.size(); ++m) {
        FrameMetrics* f = &summary.modes[m].frames[t];
        FrameMetricsOf(options, now, m, f);
        metrics.push_back(f);
      }
      if (t + 1 < n) {
        FrameSet next = LoadFrameSet(options, truth_sequence, sequences, t + 1);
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
    // The statistics of one per-frame value.
    auto stats = [&mode](auto value) {
      std::vector<double> values;
      for (const FrameMetrics& f : mode.frames) values.push_back(value(f));
      return ComputeStats(values);
    };
    mode.psnr = stats([](const FrameMetrics& f) { return f.psnr; });
    mode.ssim = stats([](const FrameMetrics& f) { return f.ssim; });
    mode.tof = stats([](const FrameMetrics& f) { return f.tof; });
    mode.tde = stats([](const FrameMetrics& f) { return f.tde; });
    mode.detail_ratio = stats([](const FrameMetrics& f) { return f.detail_ratio; });
    mode.flip = stats([](const FrameMetrics& f) { return f.flip; });
    mode.head_psnr = stats([](const FrameMetrics& f) { return f.head.psnr; });
    mode.head_ssim = stats([](const FrameMetrics& f) { return f.head.ssim; });
    mode.head_detail_ratio = stats([](const FrameMetrics& f) { return f.head.detail_ratio; });
    for (const FrameMetrics& f : mode.frames) {
      mode.psnr_capped_frames += f.psnr_capped;
      mode.empty_region_frames += f.region_pixels == 0;
    }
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

  // Outputs: the per-frame CSVs of modes an earlier evaluation there had and this one has not
  // go, so that the folder holds this evaluation only.
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (file.rfind("per_frame_", 0) != 0 || entry.path().extension() != ".csv") continue;
    const std::string name = file.substr(10, file.size() - 14);
    if (!names.count(name)) fs::remove(entry.path(), ec);
  }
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

}  // namespace vbc
