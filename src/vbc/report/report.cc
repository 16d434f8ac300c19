#include "vbc/report/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <limits>
#include <map>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <set>

#include "vbc/eval/frame_sequence.h"
#include "vbc/eval/metrics.h"
#include "vbc/eval/per_frame_csv.h"
#include "vbc/report/html.h"
#include "vbc/report/report_images.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/paths.h"
#include "vbc/util/strings.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void ReportOptions::Check() const {
  if (auto_frames < 0) VBC_THROW_INPUT("ReportOptions.auto_frames = {}: must be >= 0", auto_frames);
  for (const int f : frames)
    if (f < 0) VBC_THROW_INPUT("ReportOptions.frames: frame {} must be >= 0", f);
  if (tile_height < 32 || tile_height > 1024)
    VBC_THROW_INPUT("ReportOptions.tile_height = {}: must be in [32, 1024]", tile_height);
  if (!(crop_padding >= 0 && crop_padding <= 2))
    VBC_THROW_INPUT("ReportOptions.crop_padding = {}: must be in [0, 2]", crop_padding);
  if (!(heat_max_error > 0 && heat_max_error <= 255))
    VBC_THROW_INPUT("ReportOptions.heat_max_error = {}: must be in (0, 255]", heat_max_error);
  if (jpeg_quality < 1 || jpeg_quality > 100)
    VBC_THROW_INPUT("ReportOptions.jpeg_quality = {}: must be in [1, 100]", jpeg_quality);
  plot.Check();
  timeline.Check();
}

std::vector<int> ChooseReportFrames(int num_frames, int count, int worst) {
  std::set<int> frames;
  if (num_frames > 0 && count > 0) {
    if (count == 1 || num_frames == 1) {
      frames.insert(0);
    } else {
      for (int i = 0; i < count; ++i)
        frames.insert(static_cast<int>(std::lround(double(i) * (num_frames - 1) / (count - 1))));
    }
  }
  if (worst >= 0 && worst < num_frames) frames.insert(worst);
  return {frames.begin(), frames.end()};
}

std::vector<int> ParseFrameList(const std::string& text, const std::string& source) {
  std::vector<int> frames;
  for (const std::string& item : SplitString(text, ',')) {
    const std::string s = Trim(item);
    size_t end = 0;
    int value = -1;
    try {
      value = std::stoi(s, &end);
    } catch (const std::exception&) {
      end = 0;
    }
    if (s.empty() || end != s.size() || value < 0)
      throw InputError(source, "'" + s + "'", "frame numbers >= 0 separated by commas expected");
    frames.push_back(value);
  }
  return frames;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Which way a metric is better.
enum class Better { kHigher, kLower, kNearOne };

// The eval metrics the report shows, in table and plot order; psnr and ssim first (the strips'
// captions and the worst frame read them by position).
struct MetricColumn {
  const char* key;    // summary.json key and per-frame CSV column
  const char* title;
  int decimals;
  Better better;
};
constexpr std::array<MetricColumn, 6> kMetrics = {{{"psnr", "PSNR [dB]", 2, Better::kHigher},
                                                   {"ssim", "SSIM", 4, Better::kHigher},
                                                   {"detail_ratio", "detail ratio", 3, Better::kNearOne},
                                                   {"flip", "FLIP", 4, Better::kLower},
                                                   {"tof", "tOF [px]", 3, Better::kLower},
                                                   {"tde", "tDE [8-bit]", 2, Better::kLower}}};
constexpr int kNumMetrics = static_cast<int>(kMetrics.size());
// The head metrics (summary.json modes.<name>.head), shown in their own table.
constexpr std::array<MetricColumn, 3> kHeadMetrics = {{{"psnr", "head PSNR [dB]", 2, Better::kHigher},
                                                       {"ssim", "head SSIM", 4, Better::kHigher},
                                                       {"detail_ratio", "head detail ratio", 3, Better::kNearOne}}};

// Per-frame metrics of one mode (per_frame_<mode>.csv): values[metric][frame] in kMetrics order,
// NaN if empty or if the CSV has no such column (CSVs written before the column existed).
struct PerFrame {
  std::array<std::vector<double>, kNumMetrics> values;
  int frames() const { return static_cast<int>(values[0].size()); }
};

PerFrame ReadPerFrameCsv(const fs::path& file) {
  const PerFrameMetrics csv = ReadPerFrameMetrics(file, {"frame", "psnr", "ssim", "tof", "tde"});
  PerFrame p;
  for (int m = 0; m < kNumMetrics; ++m) {
    const std::vector<double>* column = csv.Column(kMetrics[m].key);
    p.values[m] = column ? *column : std::vector<double>(csv.frames(), kNaN);
  }
  return p;
}

std::string Num(double value, int decimals) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : "-";
}
std::string Num(const Json& value, int decimals) {
  return value.is_number() ? Num(value.get<double>(), decimals) : "-";
}

std::string Esc(const std::string& s) { return HtmlEscape(s); }

std::string Note(const std::string& text) { return "<p class=\"note\">" + Esc(text) + "</p>\n"; }

std::string Img(const std::string& uri, const std::string& alt, const std::string& cls = "") {
  return fmt::format("<img src=\"{}\" alt=\"{}\"{}>", uri, Esc(alt),
                     cls.empty() ? "" : " class=\"" + cls + "\"");
}

constexpr char kStyle[] = R"(
:root { --ink:#1d2330; --muted:#5b6475; --line:#d9dde5; --accent:#2f6fdb; --best:#e3f4e1; }
* { box-sizing: border-box; }
body { margin: 0; font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
       color: var(--ink); background: #f4f6f9; }
main { max-width: 1240px; margin: 0 auto; padding: 24px 28px 60px; }
header { background: #1d2330; color: #fff; padding: 22px 28px; }
header h1 { margin: 0 0 4px; font-size: 26px; max-width: 1240px; margin: 0 auto; }
header p { margin: 4px auto 0; color: #c6cbd6; max-width: 1240px; }
section { background: #fff; border: 1px solid var(--line); border-radius: 8px;
          padding: 18px 22px; margin: 18px 0; }
h2 { font-size: 19px; margin: 0 0 12px; border-bottom: 2px solid var(--accent); padding-bottom: 4px; }
h3 { font-size: 16px; margin: 16px 0 8px; }
table { border-collapse: collapse; margin: 6px 0 10px; font-variant-numeric: tabular-nums; }
th, td { border: 1px solid var(--line); padding: 4px 10px; text-align: left; vertical-align: top; }
th { background: #eef1f6; font-weight: 600; }
td.num { text-align: right; }
td.best { background: var(--best); font-weight: 700; }
tr.diff td { background: #fff6df; }
.range { display: block; color: var(--muted); font-size: 12px; font-weight: 400; }
.note { color: #8a5a00; background: #fff6df; border-left: 4px solid #f0b429; padding: 6px 10px; }
.muted { color: var(--muted); }
img.wide { max-width: 100%; height: auto; border: 1px solid var(--line); }
.strip { margin: 10px 0 22px; }
.tiles { display: flex; flex-wrap: wrap; gap: 8px; align-items: flex-start; margin-bottom: 8px; }
figure { margin: 0; text-align: center; }
figure img { display: block; max-width: 100%; border: 1px solid var(--line); background: #fff; }
figcaption { font-size: 12.5px; color: var(--muted); margin-top: 2px; }
figcaption b { color: var(--ink); }
.legend { display: flex; align-items: center; gap: 8px; font-size: 13px; color: var(--muted); }
.legend img { height: 14px; width: 260px; border: 1px solid var(--line); }
.swatch { display: inline-block; width: 14px; height: 14px; background: rgb(200,200,200);
          border: 1px solid var(--line); vertical-align: middle; }
.share { display: flex; height: 22px; border-radius: 4px; overflow: hidden; max-width: 700px;
         border: 1px solid var(--line); margin: 6px 0 10px; }
.share .s2s { background: #3a7bd5; } .share .f2s { background: repeating-linear-gradient(
  45deg, #f0a13a, #f0a13a 5px, #f7c98a 5px, #f7c98a 9px); }
dl.run { display: grid; grid-template-columns: max-content 1fr; gap: 2px 14px; margin: 0; }
dl.run dt { color: var(--muted); } dl.run dd { margin: 0; word-break: break-all; }
pre { background: #f7f8fa; border: 1px solid var(--line); padding: 8px; overflow-x: auto; }
#image-check { color: var(--muted); font-size: 12px; }
)";

// Checks the images once loaded and counts script errors (read back by the screenshot test).
constexpr char kScript[] = R"(
window.addEventListener('load', function () {
  var images = document.images, ok = 0;
  for (var i = 0; i < images.length; ++i)
    if (images[i].complete && images[i].naturalWidth > 0) ++ok;
  document.body.dataset.imagesOk = ok + '/' + images.length;
  document.getElementById('image-check').textContent =
      ok + ' of ' + images.length + ' images decoded';
});
)";
constexpr char kErrorScript[] = R"(
window.addEventListener('error', function () {
  document.body.dataset.jsErrors = String(Number(document.body.dataset.jsErrors || 0) + 1);
});
)";

struct Mode {
  std::string name;
  fs::path folder;
  const Json* eval = nullptr;  // modes.<name> of the eval summary, or null
  PerFrame per_frame;
  bool has_per_frame = false;
  Json synth;  // summary.json of the result folder, or null
};

// A key/value table of flattened JSON.
std::string KeyValueTable(const Json& json) {
  std::string h = "<table><tr><th>option</th><th>value</th></tr>\n";
  for (const auto& [key, value] : FlattenJson(json))
    h += "<tr><td>" + Esc(key) + "</td><td>" + Esc(value) + "</td></tr>\n";
  return h + "</table>\n";
}

// ---- sections

std::string RunSection(const ReportInputs& inputs, const Json& eval, const Plan* plan,
                       const std::vector<Mode>& modes) {
  std::string h = "<section id=\"run\"><h2>What was run</h2><dl class=\"run\">\n";
  auto row = [&h](const std::string& k, const std::string& v) {
    h += "<dt>" + Esc(k) + "</dt><dd>" + Esc(v) + "</dd>\n";
  };
  row("ground truth", inputs.truth.string());
  for (const Mode& m : modes) row("result " + m.name, m.folder.string());
  row("evaluation", inputs.eval_dir.string());
  // (value() with a Json default: a field of another type is shown, not a JSON type_error.)
  row("frames", fmt::format("{} at {}×{} pixels", JsonValueText(eval.value("frames", Json())),
                            JsonValueText(eval.value("width", Json())), JsonValueText(eval.value("height", Json()))));
  if (plan) {
    row("plan", inputs.plan.string());
    for (const auto& [key, value] : {std::pair{"database", plan->database}, {"query", plan->query}, {"actor", plan->actor}})
      if (!value.empty()) row(key, value);
  } else {
    row("plan", "none given");
  }
  return h + "</dl></section>\n";
}

// Where the flicker is: each mode's tDE split by zone (eval summary's tde_zones), when present.
std::string TdeZonesTable(const std::vector<Mode>& modes) {
  std::array<const char*, kNumTdeZones> zone_names;
  for (int z = 0; z < kNumTdeZones; ++z) zone_names[z] = ToString(static_cast<TdeZone>(z));
  std::string rows;
  for (const Mode& mode : modes) {
    if (!mode.eval || !mode.eval->contains("tde_zones") || !(*mode.eval)["tde_zones"].is_object()) continue;
    const Json& zones = (*mode.eval)["tde_zones"];
    rows += "<tr><td><b>" + Esc(mode.name) + "</b></td>";
    for (const char* zone : zone_names) {
      const Json z = zones.value(zone, Json::object());
      const Json share = z.is_object() ? z.value("share", Json()) : Json();
      rows += fmt::format("<td class=\"num\">{}<span class=\"range\">{}% of pixels</span></td>",
                          Num(z.is_object() ? z.value("tde", Json()) : Json(), 3),
                          share.is_number() ? fmt::format("{:.0f}", 100 * share.get<double>()) : "–");
    }
    rows += "</tr>\n";
  }
  if (rows.empty()) return "";
  std::string h = "<p class=\"muted\">tDE by zone (the truth's masks of both frames): <i>interior</i>, the actor "
                  "away from its edge; <i>rim</i>, its edge; <i>swept</i>, pixels the silhouette moved over "
                  "(their tDE is the actor's colour error); <i>background</i>, the rest of the region. "
                  "The four add up to tDE.</p>\n";
  h += "<table><tr><th>mode</th>";
  for (const char* zone : zone_names) h += std::string("<th>") + zone + "</th>";
  return h + "</tr>\n" + rows + "</table>\n";
}

// The best of the modes' values of a metric, NaN when none has one.
double BestValue(const std::vector<const Json*>& values, Better better) {
  double best = kNaN;
  auto score = [better](double x) { return better == Better::kNearOne ? -std::abs(x - 1) : better == Better::kHigher ? x : -x; };
  for (const Json* v : values) {
    if (!v || !v->is_number()) continue;
    const double x = v->get<double>();
    if (!std::isfinite(best) || score(x) > score(best)) best = x;
  }
  return best;
}

// A mean with its min–max below, highlighted when it is the best.
std::string StatsCell(const Json& group, const MetricColumn& metric, double best) {
  const Json v = group.value(metric.key, Json());
  const Json lo = group.contains("min") ? group["min"].value(metric.key, Json()) : Json();
  const Json hi = group.contains("max") ? group["max"].value(metric.key, Json()) : Json();
  const bool is_best = v.is_number() && v.get<double>() == best;
  return fmt::format("<td class=\"num{}\">{}<span class=\"range\">{} – {}</span></td>",
                     is_best ? " best" : "", Num(v, metric.decimals), Num(lo, metric.decimals),
                     Num(hi, metric.decimals));
}

// Head metrics (eval summary's modes.<name>.head), when any mode has some.
std::string HeadTable(const std::vector<Mode>& modes, const Json& eval) {
  std::vector<const Json*> heads;
  bool any = false;
  for (const Mode& mode : modes) {
    const Json* head = mode.eval && mode.eval->contains("head") ? &(*mode.eval)["head"] : nullptr;
    heads.push_back(head);
    any = any || (head && head->is_object() && head->contains("frames") && (*head)["frames"].is_number() &&
                  (*head)["frames"].get<double>() > 0);
  }
  if (!any) {
    return eval.contains("head_masks") && eval["head_masks"] == true
               ? Note("No frame shows the truth's head: no head metrics.")
               : Note("The truth has no head_masks/ (rendered before vbc wrote them): no head metrics.");
  }
  std::string h = "<p class=\"muted\">Over the truth's head pixels (its head facets as rendered); "
                  "the detail ratio over those inside the eroded actor mask; means over the frames "
                  "that show the head.</p>\n<table><tr><th>mode</th>";
  for (const MetricColumn& metric : kHeadMetrics) h += std::string("<th>") + metric.title + "</th>";
  h += "<th>frames</th></tr>\n";
  std::array<double, kHeadMetrics.size()> best;
  for (size_t k = 0; k < kHeadMetrics.size(); ++k) {
    std::vector<const Json*> values;
    for (const Json* head : heads) values.push_back(head && head->contains(kHeadMetrics[k].key) ? &(*head)[kHeadMetrics[k].key] : nullptr);
    best[k] = BestValue(values, kHeadMetrics[k].better);
  }
  for (size_t i = 0; i < modes.size(); ++i) {
    if (!heads[i]) continue;
    h += "<tr><td><b>" + Esc(modes[i].name) + "</b></td>";
    for (size_t k = 0; k < kHeadMetrics.size(); ++k) h += StatsCell(*heads[i], kHeadMetrics[k], best[k]);
    h += "<td class=\"num\">" + Esc(JsonValueText(heads[i]->value("frames", Json()))) + "</td></tr>\n";
  }
  return h + "</table>\n";
}

std::string MetricsSection(const std::vector<Mode>& modes, const Json& eval) {
  std::string h = "<section id=\"metrics\"><h2>Metrics</h2>\n";
  h += "<p class=\"muted\">Means over the frames (tOF, tDE over frame pairs) on the actor region "
       "(the detail ratio: on the truth's actor mask eroded by a few pixels); below each mean its "
       "min–max. Best per column highlighted: PSNR, SSIM higher; FLIP (Andersson et al. 2020, the perceived difference in [0, 1]), tOF, tDE lower; the detail "
       "ratio (the result's mean |Laplacian| of the slightly blurred grey image over the truth's) "
       "nearest 1 (below 1 blurred, above 1 sharpened or noisy).</p>\n";
  std::array<double, kNumMetrics> best;
  for (int m = 0; m < kNumMetrics; ++m) {
    std::vector<const Json*> values;
    for (const Mode& mode : modes)
      values.push_back(mode.eval && mode.eval->contains(kMetrics[m].key) ? &(*mode.eval)[kMetrics[m].key] : nullptr);
    best[m] = BestValue(values, kMetrics[m].better);
  }
  h += "<table><tr><th>mode</th>";
  for (const MetricColumn& metric : kMetrics) h += std::string("<th>") + metric.title + "</th>";
  h += "<th>capped PSNR frames</th><th>empty-region frames</th></tr>\n";
  for (const Mode& mode : modes) {
    h += "<tr><td><b>" + Esc(mode.name) + "</b></td>";
    if (!mode.eval) {
      h += fmt::format("<td colspan=\"{}\" class=\"muted\">not in the eval summary</td></tr>\n", kNumMetrics + 2);
      continue;
    }
    const Json& e = *mode.eval;
    for (int m = 0; m < kNumMetrics; ++m) h += StatsCell(e, kMetrics[m], best[m]);
    h += fmt::format("<td class=\"num\">{}</td><td class=\"num\">{}</td></tr>\n",
                     Esc(JsonValueText(e.value("psnr_capped_frames", Json()))),
                     Esc(JsonValueText(e.value("empty_region_frames", Json()))));
  }
  h += "</table>\n";
  h += HeadTable(modes, eval);
  h += TdeZonesTable(modes);
  if (eval.contains("seconds") && eval["seconds"].is_number())
    h += fmt::format("<p class=\"muted\">Evaluation took {:.1f} s.</p>\n", eval["seconds"].get<double>());
  return h + "</section>\n";
}

std::string PlotsSection(const ReportOptions& options, const std::vector<Mode>& modes,
                         const Json& eval, int* images) {
  std::string h = "<section id=\"plots\"><h2>Per-frame metrics</h2>\n";
  std::vector<PlotPanel> panels(kNumMetrics);
  const double cap = eval.contains("options") && eval["options"].contains("psnr_cap_db") &&
                             eval["options"]["psnr_cap_db"].is_number()
                         ? eval["options"]["psnr_cap_db"].get<double>()
                         : std::numeric_limits<double>::infinity();
  for (int m = 0; m < kNumMetrics; ++m) {
    panels[m].title = kMetrics[m].title;
    if (m == 0) panels[m].y_ceiling = cap;
    for (const Mode& mode : modes)
      if (mode.has_per_frame) panels[m].series.push_back({mode.name, mode.per_frame.values[m]});
  }
  if (panels[0].series.empty()) return h + Note("No per-frame metrics.") + "</section>\n";
  h += "<p class=\"muted\">tOF and tDE of frame t belong to the pair (t, t+1).</p>\n";
  h += Img(ImageDataUri(PlotCurves(options.plot, panels), DataUriFormat::kPng), "per-frame metrics",
           "wide");
  ++*images;
  return h + "</section>\n";
}

std::string RetrievalSection(const ReportOptions& options, const Plan* plan, int* images,
                             std::vector<std::string>* notes) {
  std::string h = "<section id=\"retrieval\"><h2>Retrieval</h2>\n";
  if (!plan) {
    notes->push_back("no plan: the retrieval timeline and the share of frames are not shown");
    return h + Note("No plan given (--plan plan.json): the retrieval timeline and the share of "
                    "frames matched sequence-to-sequence are not shown.") +
           "</section>\n";
  }
  // Share of target frames per kind of match.
  const int total = plan->num_frames(), s2s = plan->NumSequenceFrames();
  const int f2s = total - s2s;
  const double s2s_pct = total ? 100.0 * s2s / total : 0;
  h += "<h3>Share of frames</h3>\n";
  h += fmt::format("<div class=\"share\"><div class=\"s2s\" style=\"width:{:.2f}%\"></div>"
                   "<div class=\"f2s\" style=\"width:{:.2f}%\"></div></div>\n",
                   s2s_pct, 100 - s2s_pct);
  std::string ratio = s2s == 0   ? "no sequence-to-sequence frames"
                      : f2s == 0 ? "0:1 (all sequence-to-sequence)"
                                 : fmt::format("1:{:.2f}", double(s2s) / f2s);
  h += "<table><tr><th>target frames</th><th>sequence-to-sequence</th><th>frame-to-sequence</th>"
       "<th>frame-to-sequence : sequence-to-sequence</th><th>sequences</th><th>transitions</th>"
       "<th>holds</th></tr>\n";
  h += fmt::format(
      "<tr><td class=\"num\">{}</td><td class=\"num\">{} ({:.1f}%)</td><td class=\"num\">{} "
      "({:.1f}%)</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>"
      "<td class=\"num\">{}</td></tr></table>\n",
      total, s2s, s2s_pct, f2s, 100 - s2s_pct, ratio, plan->sequences.size(), plan->transitions.size(),
      plan->NumHolds());
  h += "<h3>Timeline</h3>\n<p class=\"muted\">Target frames left to right, coloured by the "
       "database sequence and camera they come from (paper Fig. 3): sequence-to-sequence "
       "stretches solid, frame-to-sequence stretches hatched.</p>\n";
  h += Img(ImageDataUri(DrawPlanTimeline(options.timeline, *plan), DataUriFormat::kPng),
           "retrieval timeline", "wide");
  ++*images;
  return h + "</section>\n";
}

// Metric value of mode `m` at frame t, or NaN.
double FrameValue(const Mode& mode, int metric, int t) {
  if (!mode.has_per_frame || t >= mode.per_frame.frames()) return kNaN;
  return mode.per_frame.values[metric][t];
}

std::string StripsSection(const ReportOptions& options, const FrameSequence& truth,
                          const std::vector<FrameSequence>& results, const std::vector<Mode>& modes,
                          const std::vector<int>& frames, int worst, const std::string& worst_mode,
                          const MetricsOptions& metrics, int* images) {
  std::string h = "<section id=\"frames\"><h2>Frames</h2>\n";
  h += fmt::format(
      "<p class=\"muted\">Truth and each mode, cropped to the actor (union of the masks, padded). "
      "Below: the error max over channels |result − truth| on the metrics' actor region.</p>\n"
      "<div class=\"legend\">0 {} {:g}+ (8-bit units) &nbsp; <span class=\"swatch\"></span> "
      "outside the actor region</div>\n",
      Img(ImageDataUri(HeatMapLegend(256, 12), DataUriFormat::kPng), "error colour scale"),
      options.heat_max_error);
  ++*images;
  const fs::path backdrop_dir = truth.folder / "backdrop";
  auto tile = [&](const cv::Mat& image, const cv::Rect& crop, DataUriFormat format,
                  const std::string& alt, const std::string& caption) {
    ++*images;
    // The figure is as wide as its image, so heat maps line up under their results.
    const cv::Mat scaled = ResizeToHeight(image(crop), options.tile_height);
    return fmt::format("<figure style=\"width:{}px\">", scaled.cols + 2) +
           Img(ImageDataUri(scaled, format, options.jpeg_quality), alt) + "<figcaption>" +
           caption + "</figcaption></figure>";
  };
  for (const int t : frames) {
    const EvalFrame truth_frame = LoadFrame(truth, t);
    const fs::path backdrop_file = backdrop_dir / truth.frame_files[t].filename();
    const cv::Mat backdrop =
        fs::exists(backdrop_file) ? cv::imread(backdrop_file.string(), cv::IMREAD_COLOR) : cv::Mat();
    std::vector<EvalFrame> result_frames;
    std::vector<cv::Mat> masks = {truth_frame.mask};
    for (const FrameSequence& r : results) {
      result_frames.push_back(LoadFrame(r, t));
      masks.push_back(result_frames.back().mask);
    }
    const cv::Rect crop = ActorCrop(masks, truth.size, options.crop_padding);

    h += fmt::format("<div class=\"strip\"><h3>Frame {}{}</h3>\n<div class=\"tiles\">", t,
                     t == worst ? " <span class=\"muted\">(lowest " + Esc(worst_mode) + " PSNR)</span>"
                                : "");
    h += tile(ReadDisplayFrame(truth.frame_files[t], backdrop), crop, DataUriFormat::kJpeg,
              fmt::format("truth frame {}", t), "<b>truth</b>");
    for (size_t i = 0; i < modes.size(); ++i) {
      h += tile(result_frames[i].bgr, crop, DataUriFormat::kJpeg,
                fmt::format("{} frame {}", modes[i].name, t),
                fmt::format("<b>{}</b> · {} dB · SSIM {}", Esc(modes[i].name),
                            Num(FrameValue(modes[i], 0, t), 2), Num(FrameValue(modes[i], 1, t), 3)));
    }
    h += "</div>\n<div class=\"tiles\">";
    // Heat maps under their results; an empty slot under the truth keeps the columns aligned.
    const int slot_width = ResizeToHeight(cv::Mat(crop.size(), CV_8UC1), options.tile_height).cols;
    h += fmt::format("<figure style=\"width:{}px\"><figcaption>error →</figcaption></figure>",
                     slot_width + 2);
    for (size_t i = 0; i < modes.size(); ++i) {
      const cv::Mat region = ActorRegion(metrics, result_frames[i].mask, truth_frame.mask);
      const cv::Mat heat =
          ErrorHeatMap(result_frames[i].bgr, truth_frame.bgr, region, options.heat_max_error);
      h += tile(heat, crop, DataUriFormat::kPng, fmt::format("{} error frame {}", modes[i].name, t),
                "error " + Esc(modes[i].name));
    }
    h += "</div></div>\n";
  }
  return h + "</section>\n";
}

std::string TimingsSection(const std::vector<Mode>& modes, const Plan* plan, const Json& eval) {
  std::string h = "<section id=\"timings\"><h2>Timings</h2>\n<h3>Synthesis, ms per frame</h3>\n";
  std::set<std::string> stages;
  bool any = false;
  for (const Mode& m : modes) {
    if (!m.synth.is_object()) continue;
    any = true;
    if (m.synth.contains("stage_ms") && m.synth["stage_ms"].is_object())
      for (const auto& [stage, ms] : m.synth["stage_ms"].items()) stages.insert(stage);
  }
  if (any) {
    h += "<table><tr><th>stage</th>";
    for (const Mode& m : modes) h += "<th>" + Esc(m.name) + "</th>";
    h += "</tr>\n";
    auto row = [&](const std::string& label, auto value_of) {
      h += "<tr><td>" + label + "</td>";
      for (const Mode& m : modes)
        h += "<td class=\"num\">" + (m.synth.is_object() ? Esc(value_of(m.synth)) : "-") + "</td>";
      h += "</tr>\n";
    };
    for (const std::string& stage : stages)
      row(Esc(stage), [&stage](const Json& s) {
        return s.contains("stage_ms") && s["stage_ms"].contains(stage)
                   ? Num(s["stage_ms"][stage], 2)
                   : std::string("-");
      });
    row("<b>total (wall clock)</b>", [](const Json& s) { return Num(s.value("ms_per_frame", Json()), 2); });
    row("setup, ms", [](const Json& s) { return Num(s.value("setup_ms", Json()), 1); });
    row("frames", [](const Json& s) { return JsonValueText(s.value("frames", Json())); });
    row("threads (0 = all cores)", [](const Json& s) { return JsonValueText(s.value("threads", Json())); });
    h += "</table>\n<p class=\"muted\">Stage times are summed over threads; the total is wall "
         "clock.</p>\n";
  }
  for (const Mode& m : modes)
    if (!m.synth.is_object())
      h += Note("Result '" + m.name + "': no summary.json in " + m.folder.string() +
                ", so no synthesis timings or options.");
  h += "<h3>Retrieval</h3>\n";
  if (!plan) {
    h += Note("No plan given.");
  } else {
    const PlanRunInfo& run = plan->run;
    Json timings = {{"ms_per_frame", run.ms_per_frame ? Json(*run.ms_per_frame) : Json()},
                    {"threads", run.threads ? Json(*run.threads) : Json()}};
    if (!run.stage_ms.empty()) timings["stage_ms"] = run.stage_ms;
    h += KeyValueTable(timings);
  }
  h += "<h3>Evaluation</h3>\n" +
       fmt::format("<p>{} s for {} frames.</p>\n", Num(eval.value("seconds", Json()), 2),
                   Esc(JsonValueText(eval.value("frames", Json()))));
  return h + "</section>\n";
}

std::string OptionsSection(const std::vector<Mode>& modes, const Plan* plan, const Json& eval) {
  std::string h = "<section id=\"options\"><h2>Effective options</h2>\n<h3>Retrieval</h3>\n";
  if (!plan) {
    h += Note("No plan given.");
  } else if (plan->options.is_null()) {
    h += Note("The plan has no options.");
  } else {
    h += KeyValueTable(plan->options);
  }
  // Synthesis: one column per mode, rows whose values differ between modes highlighted.
  h += "<h3>Synthesis</h3>\n";
  std::vector<std::map<std::string, std::string>> flat(modes.size());
  std::set<std::string> keys;
  bool any = false;
  for (size_t i = 0; i < modes.size(); ++i) {
    if (!modes[i].synth.is_object() || !modes[i].synth.contains("options")) continue;
    any = true;
    for (const auto& [k, v] : FlattenJson(modes[i].synth["options"])) {
      flat[i][k] = v;
      keys.insert(k);
    }
  }
  if (!any) {
    h += Note("No result folder has a summary.json with options.");
  } else {
    h += "<table><tr><th>option</th>";
    for (const Mode& m : modes) h += "<th>" + Esc(m.name) + "</th>";
    h += "</tr>\n";
    for (const std::string& k : keys) {
      std::set<std::string> values;
      std::string cells;
      for (size_t i = 0; i < modes.size(); ++i) {
        const auto it = flat[i].find(k);
        const std::string v = it == flat[i].end() ? "-" : it->second;
        if (modes[i].synth.is_object()) values.insert(v);
        cells += "<td>" + Esc(v) + "</td>";
      }
      h += std::string(values.size() > 1 ? "<tr class=\"diff\">" : "<tr>") + "<td>" + Esc(k) +
           "</td>" + cells + "</tr>\n";
    }
    h += "</table>\n";
  }
  h += "<h3>Evaluation</h3>\n";
  h += eval.contains("options") ? KeyValueTable(eval["options"]) : Note("The eval summary has no options.");
  return h + "</section>\n";
}

// The frame with the lowest finite PSNR of `mode`, or -1.
int WorstPsnrFrame(const Mode& mode) {
  int worst = -1;
  for (int t = 0; t < mode.per_frame.frames(); ++t) {
    const double v = mode.per_frame.values[0][t];
    if (std::isfinite(v) && (worst < 0 || v < mode.per_frame.values[0][worst])) worst = t;
  }
  return worst;
}

}  // namespace

ReportSummary WriteReport(const ReportOptions& options, const ReportInputs& inputs,
                          const fs::path& out_file) {
  options.Check();
  Timer timer;
  ReportSummary summary;
  summary.file = out_file;

  // Required inputs: the eval summary and the truth.
  const fs::path eval_file = inputs.eval_dir / "summary.json";
  if (!fs::is_directory(inputs.eval_dir))
    throw InputError(inputs.eval_dir.string(), "", "eval folder not found (vbc eval -o DIR)");
  if (!fs::exists(eval_file))
    throw InputError(eval_file.string(), "", "missing eval summary (vbc eval -o DIR writes it)");
  const Json eval = ReadJsonFile(eval_file);
  if (!eval.is_object() || !eval.contains("modes") || !eval["modes"].is_object())
    throw InputError(eval_file.string(), "", "not a vbc eval summary (\"modes\" expected)");
  if (!fs::is_directory(inputs.truth))
    throw InputError(inputs.truth.string(), "", "ground-truth folder not found");
  const FrameSequence truth = OpenFrameSequence(inputs.truth);

  // Modes: as given, else the eval summary's.
  std::vector<std::pair<std::string, fs::path>> specs = inputs.results;
  if (specs.empty()) {
    for (const auto& [name, mode] : eval["modes"].items())
      specs.emplace_back(name, PathFromFile(eval_file, GetJsonFieldOr<std::string>(mode, "result", "", eval_file.string())));
  }
  if (specs.empty()) throw InputError(eval_file.string(), "", "no modes and no results given");
  std::vector<Mode> modes;
  std::vector<FrameSequence> results;
  for (const auto& [name, folder] : specs) {
    Mode m;
    m.name = name;
    m.folder = folder;
    if (eval["modes"].contains(name)) m.eval = &eval["modes"][name];
    const fs::path csv = inputs.eval_dir / fmt::format("per_frame_{}.csv", name);
    if (m.eval) {
      m.per_frame = ReadPerFrameCsv(csv);
      m.has_per_frame = true;
    } else {
      summary.notes.push_back("mode '" + name + "' is not in " + eval_file.string());
    }
    results.push_back(OpenFrameSequence(folder));
    CheckSequencesMatch(results.back(), truth);
    const fs::path synth_file = folder / "summary.json";
    if (fs::exists(synth_file)) {
      m.synth = ReadJsonFile(synth_file);
    } else {
      summary.notes.push_back("no summary.json in " + folder.string());
    }
    modes.push_back(std::move(m));
  }

  // Frames to show.
  int worst = -1;
  std::string worst_mode = options.worst_mode;
  const Mode* worst_source = nullptr;
  for (const Mode& m : modes)
    if (m.name == worst_mode && m.has_per_frame) worst_source = &m;
  if (!worst_source && !modes.empty() && modes[0].has_per_frame) worst_source = &modes[0];
  if (worst_source) {
    worst = WorstPsnrFrame(*worst_source);
    worst_mode = worst_source->name;
  }
  const int n = truth.num_frames();
  if (options.frames.empty()) {
    summary.frames = ChooseReportFrames(n, options.auto_frames, options.add_worst_frame ? worst : -1);
  } else {
    for (const int f : options.frames)
      if (f >= n)
        VBC_THROW_INPUT("--frames: frame {} is outside the {} frames of {}", f, n, inputs.truth.string());
    summary.frames = options.frames;
  }

  // Optional plan.
  std::optional<Plan> read_plan;
  if (!inputs.plan.empty()) read_plan = ReadPlan(inputs.plan);
  const Plan* plan = read_plan ? &*read_plan : nullptr;

  MetricsOptions metrics;
  if (eval.contains("options") && eval["options"].contains("region_dilation_px"))
    metrics.region_dilation_px = eval["options"]["region_dilation_px"].get<int>();

  // The page.
  const std::string title = options.title.empty() ? "vbc report" : options.title;
  std::string body;
  body += RunSection(inputs, eval, plan, modes);
  body += MetricsSection(modes, eval);
  body += PlotsSection(options, modes, eval, &summary.images);
  body += RetrievalSection(options, plan, &summary.images, &summary.notes);
  body += StripsSection(options, truth, results, modes, summary.frames, worst, worst_mode, metrics,
                        &summary.images);
  body += TimingsSection(modes, plan, eval);
  body += OptionsSection(modes, plan, eval);

  std::string mode_names;
  for (const Mode& m : modes) mode_names += (mode_names.empty() ? "" : ", ") + m.name;
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  html += "<title>" + Esc(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n";
  html += "<body data-js-errors=\"0\">\n<script>" + std::string(kErrorScript) + "</script>\n";
  html += "<header><h1>" + Esc(title) + "</h1>\n<p>" +
          Esc(fmt::format("{} frames · modes: {}", n, mode_names)) + "</p></header>\n<main>\n";
  html += body;
  html += "<p id=\"image-check\">images not checked</p>\n</main>\n<script>" + std::string(kScript) +
          "</script>\n</body>\n</html>\n";

  WriteBytesAtomically(out_file, html);
  summary.bytes = static_cast<int64_t>(html.size());
  summary.seconds = timer.ElapsedSeconds();
  return summary;
}

}  // namespace vbc
