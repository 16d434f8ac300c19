// `vbc report`: one self-contained HTML page (report.html) of a synthesis run, for people to read
// and for the demo. Everything is inline: images are base64 data: URIs (PNG or JPEG), the CSS and
// a small script are in the page, nothing is fetched from the network.
//
// Sections, in order:
//  1. title and what was run (truth, result folders, eval folder, plan with its database/query);
//  2. metrics table: mean PSNR/SSIM/detail ratio/FLIP/tOF/tDE per mode with min–max, the best
//     mode per column highlighted (eval summary.json), the head metrics' table (PSNR, SSIM,
//     detail ratio over the truth's head pixels; a note when the truth has no head masks) and
//     tDE by zone;
//  3. per-frame metric plots (PlotCurves of the per_frame_<mode>.csv files);
//  4. retrieval: the timeline (DrawPlanTimeline, paper Fig. 3) and the share of target frames
//     matched sequence-to-sequence vs frame-to-sequence (plan.json);
//  5. frame strips: for each chosen frame the truth and every mode, cropped to the actor, and an
//     error heat map per mode with its colour scale;
//  6. timings: ms per frame per synthesis stage and in total per mode (each result's
//     summary.json), retrieval and eval timings;
//  7. effective options: retrieval (plan), synthesis (per mode, differences highlighted), eval.
// An optional input that is missing (no plan, a result folder without summary.json) leaves a note
// in its section. Every string from a file is HTML-escaped.
//
// The page's script checks on load that every <img> decoded (complete and naturalWidth > 0) and
// writes "loaded/total" into <body data-images-ok> and #image-check; JavaScript errors go into
// <body data-js-errors>. The screenshot test reads both from Chromium's --dump-dom.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vbc/eval/metrics_plot.h"
#include "vbc/retrieval/plan_view.h"

namespace vbc {

struct ReportOptions {
  // Page title; "" = "vbc report".
  std::string title;
  // Frames shown as strips (positions in the sorted frame sequence, as in the eval CSVs).
  // Empty = `auto_frames` evenly spaced frames (first to last) plus the worst frame.
  std::vector<int> frames;
  // Number of evenly spaced frames when `frames` is empty; >= 0.
  int auto_frames = 4;
  // With automatic frames: add the frame with the lowest PSNR of mode `worst_mode`.
  bool add_worst_frame = true;
  // Mode whose worst PSNR frame is added ("" or absent = the first mode).
  std::string worst_mode = "full";
  // Height of each image tile in the strips, pixels; in [32, 1024].
  int tile_height = 300;
  // Crop margin around the actor, fraction of the actor box's longer side; in [0, 2].
  double crop_padding = 0.08;
  // Error shown at the top of the heat maps' colour scale, 8-bit units; in (0, 255].
  double heat_max_error = 64;
  // Quality of the JPEG-encoded frame tiles; in [1, 100]. Plots and heat maps are PNG.
  int jpeg_quality = 90;
  PlotOptions plot{.panel_width = 520, .panel_height = 260, .columns = 2};
  PlanTimelineOptions timeline;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

struct ReportInputs {
  // `vbc eval` output folder (summary.json, per_frame_<mode>.csv); required.
  std::filesystem::path eval_dir;
  // Ground-truth folder (`vbc studio render`); required. Its backdrop/ is used for display.
  std::filesystem::path truth;
  // (mode name, `vbc synth` folder) in display order. Empty = the eval summary's modes with
  // their `result` paths (relative ones taken relative to the current folder).
  std::vector<std::pair<std::string, std::filesystem::path>> results;
  // plan.json of `vbc retrieve`; optional (empty = the retrieval sections say so).
  std::filesystem::path plan;
};

struct ReportSummary {
  std::filesystem::path file;
  int64_t bytes = 0;
  int images = 0;                  // <img> elements embedded
  std::vector<int> frames;         // frames shown as strips
  std::vector<std::string> notes;  // missing optional inputs, as noted in the page
  double seconds = 0;
};

// Writes the report to `out_file` atomically (temporary file + rename). InputError for bad
// options, a missing eval summary.json or per-frame CSV (naming the file), an unreadable truth or
// result folder, frame counts that differ from the truth's, a frame outside the sequence.
ReportSummary WriteReport(const ReportOptions& options, const ReportInputs& inputs,
                          const std::filesystem::path& out_file);

// The automatic frame choice: `count` evenly spaced frames of [0, num_frames) including the first
// and the last, plus `worst` when >= 0; sorted, without duplicates.
std::vector<int> ChooseReportFrames(int num_frames, int count, int worst);

// Parses "0,30,60" into frame numbers; InputError naming `source` for anything else.
std::vector<int> ParseFrameList(const std::string& text, const std::string& source);

}  // namespace vbc
