// `vbc eval`: compares one or more results (modes: full, static, best-frame, ...) with the ground
// truth frame by frame (DESIGN.md §7; the metrics are defined in metrics.h).
//
// Metrics per frame (metrics.h, detail.h, flip.h): PSNR, SSIM and the mean ꟻLIP error over the
// actor region; the detail ratio over the truth's eroded actor mask; tOF and tDE (by zone) of the
// pair (t, t+1); and head metrics — PSNR, SSIM over the truth's head pixels (its head_masks/, as
// `vbc studio render` writes them), the detail ratio over those of them inside the eroded mask.
//
// Outputs in out_dir, each written atomically:
//  - per_frame_<mode>.csv: `frame,psnr,ssim,tof,tde,detail_ratio,flip,head_psnr,head_ssim,
//    head_detail_ratio` per frame; tof/tde of row t belong to the pair (t, t+1), so the last row
//    leaves them empty, as does a frame whose region is empty (and the head columns a frame
//    without head pixels).
//  - summary.json: `frames`, `truth`, `head_masks` (whether the truth has them), `options`, and per
//    mode `modes.<name>.{psnr,ssim,tof,tde,detail_ratio,flip}` (means over frames; tof/tde over
//    frame pairs), `.min.{...}`, `.max.{...}`, `.result`, `.psnr_capped_frames`,
//    `.empty_region_frames`, `.head.{psnr,ssim,detail_ratio,frames}` (means over the frames with
//    head pixels, and their count) with `.head.min.{...}`, `.head.max.{...}`, and
//    `.tde_zones.<zone>.{tde,share}` for the zones interior, rim, swept, background (metrics.h:
//    each zone's part of tDE, which add up to `tde`, and its share of the region's pixels, means
//    over frame pairs). A metric without any value is null.
//  - metrics.png: per-frame curves, one panel per metric, one line per mode; capped PSNRs are
//    drawn on a band at the top of the PSNR panel (labelled ">=cap") instead of stretching it.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vbc/eval/detail.h"
#include "vbc/eval/flip.h"
#include "vbc/eval/metrics.h"
#include "vbc/eval/metrics_plot.h"
#include "vbc/util/json_io.h"
#include "vbc/util/progress.h"

namespace vbc {

struct EvalOptions {
  MetricsOptions metrics;
  DetailOptions detail;
  FlipOptions flip;
  PlotOptions plot;
  ProgressOptions progress;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// Metrics over the truth's head pixels; NaN when the frame has none (or the truth no head_masks/).
struct HeadMetrics {
  double psnr = 0;          // dB, at most options.metrics.psnr_cap_db.
  double ssim = 0;          // In [-1, 1].
  double detail_ratio = 0;  // Over the head pixels inside the eroded truth mask.
  int64_t pixels = 0;       // Head pixels.
};

// Metrics of frame t of one mode. NaN where undefined: tof/tde of the last frame, every metric of
// a frame whose actor region is empty (actor absent from both result and truth), the detail ratio
// of a frame whose eroded truth mask is empty or without detail.
struct FrameMetrics {
  double psnr = 0;           // dB, at most options.metrics.psnr_cap_db.
  bool psnr_capped = false;  // psnr is the cap (identical region).
  double ssim = 0;           // In [-1, 1], 1 = identical.
  double tof = 0;            // Pixels, pair (t, t+1).
  double tde = 0;            // 8-bit units, pair (t, t+1).
  double detail_ratio = 0;   // Result's detail over the truth's (detail.h), 1 = as sharp.
  double flip = 0;           // Mean ꟻLIP error (flip.h), in [0, 1], 0 = identical.
  HeadMetrics head;
  TdeZones tde_zones;        // tde split by zone, pair (t, t+1); NaN where tde is.
  int64_t region_pixels = 0;
};

// Mean, min and max of one metric over the frames (or frame pairs) where it is defined; NaN and
// count 0 when it is nowhere defined.
struct MetricStats {
  double mean = 0, min = 0, max = 0;
  int count = 0;
};

struct ModeSummary {
  std::string name;
  std::filesystem::path result_folder;
  std::vector<FrameMetrics> frames;
  MetricStats psnr, ssim, tof, tde, detail_ratio, flip;
  MetricStats head_psnr, head_ssim, head_detail_ratio;  // over the frames with head pixels
  std::array<MetricStats, kNumTdeZones> tde_zone, tde_zone_share;  // over frame pairs
  int psnr_capped_frames = 0;
  int empty_region_frames = 0;
};

struct EvalSummary {
  int frames = 0;
  int width = 0, height = 0;
  std::filesystem::path truth_folder;
  bool head_masks = false;  // The truth has head_masks/.
  std::filesystem::path out_dir;
  std::vector<ModeSummary> modes;           // In the order given.
  std::vector<std::filesystem::path> files;  // Written files.
  double seconds = 0;
};

// Statistics over the finite values.
MetricStats ComputeStats(const std::vector<double>& values);

// Evaluates every (mode name, result folder) against the truth folder and writes the outputs.
// InputError for bad options, an empty or duplicate mode name (names: letters, digits, '_', '-',
// '.'), unreadable folders or frames, frame counts or sizes that differ from the truth's.
// Parallel over frames (TBB); the numbers do not depend on the thread count.
EvalSummary Evaluate(const EvalOptions& options,
                     const std::vector<std::pair<std::string, std::filesystem::path>>& results,
                     const std::filesystem::path& truth, const std::filesystem::path& out_dir);

// The JSON written to summary.json.
Json EvalSummaryJson(const EvalOptions& options, const EvalSummary& summary);

// Parses a `--result` value: "name=path", or "path" alone (name = the folder's name, "result" if
// it has none). InputError for an empty name or path.
std::pair<std::string, std::filesystem::path> ParseResultSpec(const std::string& spec);

// For the CLI: parses the result specs and calls Evaluate. InputError when there is no result.
EvalSummary RunEvalCommand(const EvalOptions& options, const std::vector<std::string>& result_specs,
                           const std::string& truth, const std::string& out_dir);

// Human-readable table of the summary (one row per mode, means with min–max), ending in "\n".
std::string EvalSummaryText(const EvalSummary& summary);

}  // namespace vbc
