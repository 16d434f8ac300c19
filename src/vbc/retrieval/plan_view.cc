#include "vbc/retrieval/plan_view.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What the viewer shows of optional values: NaN (shown as "-") when absent.
template <typename T>
double OrNaN(const std::optional<T>& value) {
  return value ? static_cast<double>(*value) : kNaN;
}
double V(const PlanTargetFrame& f) { return OrNaN(f.match.v); }
// The head's and the transition partner's source, or nullptr.
const PlanRef* Head(const PlanTargetFrame& f) { return f.head ? &f.head->ref : nullptr; }
const PlanRef* Partner(const PlanTargetFrame& f) { return f.transition ? &f.transition->partner : nullptr; }
std::string Name(const std::string& name, const char* prefix, int id) {
  return name.empty() ? fmt::format("{}{}", prefix, id) : name;
}

// The paper's share (Sec. 6): frame-to-sequence frames per sequence-to-sequence frames, 1:X.
std::string RatioText(const Plan& p) {
  if (p.NumSequenceFrames() == 0) return "no sequence-to-sequence frames";
  if (p.NumFrameToSequenceFrames() == 0) return "0:1 (all sequence-to-sequence)";
  return fmt::format("1:{:.2f}", static_cast<double>(p.NumSequenceFrames()) / p.NumFrameToSequenceFrames());
}

std::string Count(size_t count, const std::string& noun) {
  return fmt::format("{} {}{}", count, noun, count == 1 ? "" : "s");
}

std::string Num(double value, const char* format_spec) {
  return std::isfinite(value) ? fmt::format(fmt::runtime(format_spec), value) : "-";
}

// [begin, end) runs of consecutive frames for which key(t) is the same.
template <typename Key>
std::vector<std::pair<int, int>> Runs(int begin, int end, Key key) {
  std::vector<std::pair<int, int>> runs;
  for (int t = begin; t < end;) {
    int u = t + 1;
    while (u < end && key(u) == key(t)) ++u;
    runs.emplace_back(t, u);
    t = u;
  }
  return runs;
}

// The held source of frames [begin, end): one frame, a frame range of one source, or a count.
std::string HeldSource(const Plan& p, int begin, int end) {
  const PlanRef& first = p.frames[begin].match.ref;
  int lo = first.frame, hi = first.frame;
  for (int t = begin; t < end; ++t) {
    const PlanRef& m = p.frames[t].match.ref;
    if (m.key() != first.key()) return "several sources";
    lo = std::min(lo, m.frame), hi = std::max(hi, m.frame);
  }
  if (lo == hi) return first.LabelWithFrame();
  return fmt::format("{} frames {}-{}", first.Label(), lo, hi);
}

// ---- Colours and layout ----------------------------------------------------------------------

cv::Scalar HsvToBgr(double h, double s, double v) {
  const double c = v * s, hp = h * 6, x = c * (1 - std::abs(std::fmod(hp, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hp) % 6) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  return cv::Scalar(std::round(255 * (b + m)), std::round(255 * (g + m)),
                    std::round(255 * (r + m)));
}

// Golden-ratio hue steps give well-spread hues for any count; alternating saturation and value
// separate the neighbours that come close once there are many sources.
cv::Scalar PaletteColour(int i) {
  const double hue = std::fmod(0.58 + i * 0.6180339887498949, 1.0);
  const double saturation = (i % 2 == 0) ? 0.72 : 0.55;
  const double value = (i % 3 == 0) ? 0.90 : (i % 3 == 1) ? 0.76 : 0.97;
  return HsvToBgr(hue, saturation, value);
}

const cv::Scalar kUnknownColour(170, 170, 170);
const cv::Scalar kWhite(255, 255, 255), kInk(40, 40, 40), kGrid(225, 225, 225);

// Every (db_sequence_id, camera_index) the plan uses, in sorted order, with its name and colour.
struct Palette {
  std::map<std::pair<int, int>, std::pair<std::string, cv::Scalar>> sources;

  explicit Palette(const Plan& p) {
    auto add = [&](const PlanRef* r) {
      if (r) sources.emplace(r->key(), std::make_pair(r->Label(), cv::Scalar()));
    };
    for (const PlanSequence& s : p.sequences) add(&s.source);
    for (const PlanTargetFrame& f : p.frames) add(&f.match.ref), add(Head(f)), add(Partner(f));
    int i = 0;
    for (auto& [key, value] : sources) value.second = PaletteColour(i++);
  }
  cv::Scalar Colour(const PlanRef& r) const {
    const auto it = sources.find(r.key());
    return it != sources.end() ? it->second.second : kUnknownColour;
  }
};

cv::Vec3b ToVec3b(const cv::Scalar& c) {
  return cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]),
                   cv::saturate_cast<uchar>(c[2]));
}

cv::Scalar Mix(const cv::Scalar& a, const cv::Scalar& b, double w) { return a * (1 - w) + b * w; }

// Black or white, whichever reads better on `background`.
cv::Scalar TextColourOn(const cv::Scalar& background) {
  const double luma = 0.114 * background[0] + 0.587 * background[1] + 0.299 * background[2];
  return luma > 140 ? cv::Scalar(20, 20, 20) : kWhite;
}

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTitleScale = 0.55, kLabelScale = 0.45, kSmallScale = 0.38;
constexpr int kMarginLeft = 64, kMarginRight = 40, kMinImageWidth = 520;
constexpr int kMinMarkSpacing = 5;  // px between hold ticks / head gaps
constexpr int kTitleHeight = 30, kLegendLineHeight = 22, kAxisHeight = 34, kGap = 8;

cv::Size TextSize(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline);
}

void PutText(cv::Mat* image, const std::string& text, cv::Point origin, double scale,
             const cv::Scalar& colour = kInk) {
  cv::putText(*image, text, origin, kFont, scale, colour, 1, cv::LINE_AA);
}

// A legend entry: a swatch (solid colour, hatch, hold tick or bracket) and its text.
enum class Swatch { kSolid, kHatched, kHoldTick, kBracket };
struct LegendEntry {
  Swatch swatch;
  cv::Scalar colour;
  std::string text;
};
constexpr int kSwatchWidth = 18, kSwatchGap = 6, kEntryGap = 20;

int EntryWidth(const LegendEntry& e) {
  return kSwatchWidth + kSwatchGap + TextSize(e.text, kLabelScale).width + kEntryGap;
}

std::vector<LegendEntry> LegendEntries(const Palette& palette) {
  std::vector<LegendEntry> entries;
  for (const auto& [key, value] : palette.sources)
    entries.push_back({Swatch::kSolid, value.second, value.first});
  entries.push_back({Swatch::kHatched, cv::Scalar(150, 150, 150), "frame-to-sequence"});
  entries.push_back({Swatch::kHoldTick, kInk, "hold start"});
  entries.push_back({Swatch::kBracket, kInk, "transition window"});
  return entries;
}

// Legend lines needed at `width`, wrapping entries left to right.
int LegendLines(const std::vector<LegendEntry>& entries, int left, int right) {
  int lines = 1, x = left;
  for (const LegendEntry& e : entries) {
    const int w = EntryWidth(e);
    if (x > left && x + w > right) ++lines, x = left;
    x += w;
  }
  return lines;
}

// Hatch of frame-to-sequence stretches: diagonal stripes of the source colour on its pale tint.
bool HatchStripe(int x, int y) { return (x + y) % 8 < 3; }

}  // namespace

// ---- Text ------------------------------------------------------------------------------------

std::string PlanText(const Plan& plan, bool per_frame) {
  const Plan& p = plan;
  const int n = p.num_frames();
  std::string out;
  auto line = [&out](const std::string& s) { out += s + "\n"; };

  // Header.
  line("Retrieval plan");
  if (!p.database.empty()) line("  database      " + p.database);
  if (!p.query.empty()) line("  query         " + p.query);
  line(
      fmt::format("  frames        {} target frames: {} sequence-to-sequence, {} frame-to-sequence",
                  n, p.NumSequenceFrames(), p.NumFrameToSequenceFrames()));
  line("  share         frame-to-sequence : sequence-to-sequence = " + RatioText(p));
  line(fmt::format("  sequences     {}", p.sequences.size()));
  line(fmt::format("  transitions   {}", p.transitions.size()));
  line(fmt::format("  holds         {} (frame-to-sequence)", p.NumHolds()));
  line("  ms_per_frame  " + Num(OrNaN(p.run.ms_per_frame), "{:.3f}"));
  if (p.run.stage_ms.is_object() && !p.run.stage_ms.empty()) {
    std::string stages;
    for (const auto& [stage, ms] : p.run.stage_ms.items())
      stages += fmt::format("{}{} {}", stages.empty() ? "" : ", ", stage,
                            ms.is_number() ? Num(ms.get<double>(), "{:.1f}") : ms.dump());
    line("  stage_ms      " + stages);
  }

  // Chosen sequences.
  size_t name_width = 17;
  for (const PlanSequence& s : p.sequences)
    name_width = std::max(name_width, Name(s.source.sequence, "seq", s.source.sequence_id).size());
  line("");
  line(fmt::format("Sequences (sequence-to-sequence): {}", p.sequences.size()));
  if (!p.sequences.empty()) {
    line(fmt::format("  {:>4}  {:<11} {:>6}  {:<{}}  {:<8} {:<13} {:>10} {:>10} {:>9}", "#",
                     "target", "length", "database sequence", name_width, "camera", "db frames",
                     "Lambda", "E_dis", "mean rank"));
  }
  for (const PlanSequence& s : p.sequences) {
    line(fmt::format("  {:>4}  {:<11} {:>6}  {:<{}}  {:<8} {:<13} {:>10} {:>10} {:>9}", s.index,
                     fmt::format("{}-{}", s.target_first, s.target_last), s.length(),
                     Name(s.source.sequence, "seq", s.source.sequence_id), name_width,
                     Name(s.source.camera, "cam", s.source.camera_index),
                     fmt::format("{}-{}", s.db_first_frame.value_or(-1), s.db_last_frame.value_or(-1)),
                     Num(OrNaN(s.lambda), "{:.3e}"), Num(OrNaN(s.e_dis), "{:.4g}"),
                     Num(OrNaN(s.mean_rank), "{:.2f}")));
  }

  // Transitions.
  line("");
  line(fmt::format("Transitions: {}", p.transitions.size()));
  auto sequence_label = [&p](int s) {
    if (s == -1) return std::string("hold");
    return s >= 0 && s < static_cast<int>(p.sequences.size()) ? p.sequences[s].source.Label()
                                                              : std::string("?");
  };
  for (const PlanTransition& t : p.transitions) {
    line(fmt::format("  {:>4}  sequence {} -> {} at {}, window [{}, {}): {} -> {}", t.index, t.from,
                     t.to, t.at, t.window_begin, t.window_end, sequence_label(t.from), sequence_label(t.to)));
  }

  // Frame-to-sequence stretches and their holds.
  const auto stretches = Runs(0, n, [&p](int t) { return p.frames[t].sequence_to_sequence; });
  int num_stretches = 0;
  for (const auto& [b, e] : stretches) num_stretches += !p.frames[b].sequence_to_sequence;
  line("");
  line(fmt::format("Frame-to-sequence stretches: {} ({} frames, {} holds)", num_stretches,
                   p.NumFrameToSequenceFrames(), p.NumHolds()));
  for (const auto& [begin, end] : stretches) {
    if (p.frames[begin].sequence_to_sequence) continue;
    line(fmt::format("  target {}-{} ({} frames)", begin, end - 1, end - begin));
    for (const auto& [b, e] : Runs(begin, end, [&p](int t) { return p.frames[t].hold_start; })) {
      line(fmt::format("    hold {:<11} {:>4} frames  held {}", fmt::format("{}-{}", b, e - 1),
                       e - b, HeldSource(p, b, e)));
    }
  }

  // One line per target frame.
  if (per_frame) {
    line("");
    line(fmt::format("Per target frame: {}", n));
    line(fmt::format("  {:>6}  {:<9} {:<34} {:>5} {:>6} {:>9}  {:<34} {}", "target", "how", "match",
                     "rank", "V", "D", "head", "transition (partner, weight)"));
    for (int t = 0; t < n; ++t) {
      const PlanTargetFrame& f = p.frames[t];
      const std::string how =
          f.sequence_to_sequence ? fmt::format("seq {}", f.sequence.value_or(-1))
                                 : fmt::format("f2s h{}", f.hold_start.value_or(-1));
      std::string transition = "-";
      if (f.transition) {
        transition = fmt::format("T{} {} w={:.2f}", f.transition->transition, f.transition->partner.LabelWithFrame(),
                                 f.transition->partner_weight.value_or(0));
      }
      line(fmt::format("  {:>6}  {:<9} {:<34} {:>5} {:>6} {:>9}  {:<34} {}", t, how,
                       f.match.ref.LabelWithFrame(), f.match.rank.value_or(0), Num(V(f), "{:.0f}"),
                       Num(OrNaN(f.match.d), "{:.4g}"), f.head ? f.head->ref.LabelWithFrame() : "-", transition));
    }
  }
  return out;
}

// ---- Timeline --------------------------------------------------------------------------------

void PlanTimelineOptions::Check() const {
  if (pixels_per_frame < 0)
    VBC_THROW_INPUT("pixels_per_frame = {}: must be >= 0 (0 = automatic)", pixels_per_frame);
  if (row_height < 12 || row_height > 200)
    VBC_THROW_INPUT("row_height = {}: must be in [12, 200]", row_height);
}

int PlanTimelineLayout::FrameCentreX(int target) const {
  const int x = plot_left + static_cast<int>(std::floor((target + 0.5) * pixels_per_frame));
  return std::clamp(x, plot_left, plot_left + plot_width - 1);
}

namespace {

PlanTimelineLayout Layout(const PlanTimelineOptions& options, const Plan& p,
                          const std::vector<LegendEntry>& legend) {
  options.Check();
  PlanTimelineLayout l;
  l.frames = p.num_frames();
  const int n = l.frames;
  // Whole pixels per frame when that keeps the axis near the automatic width, so that frames
  // have equal widths; otherwise fractional.
  double s = options.pixels_per_frame;
  if (s == 0) {
    const int whole = PlanTimelineOptions::kAutomaticPlotWidth / n;
    s = whole >= 1 && whole * n >= PlanTimelineOptions::kAutomaticPlotWidth * 3 / 4
            ? whole
            : static_cast<double>(PlanTimelineOptions::kAutomaticPlotWidth) / n;
  }
  if (s * n > PlanTimelineOptions::kMaxPlotWidth)
    s = static_cast<double>(PlanTimelineOptions::kMaxPlotWidth) / n;
  l.pixels_per_frame = s;
  l.plot_left = kMarginLeft;
  l.plot_width = std::max(1, static_cast<int>(std::lround(s * n)));
  const int width = std::max(kMinImageWidth, l.plot_left + l.plot_width + kMarginRight);

  const int legend_lines = LegendLines(legend, 12, width - 12);
  int y = kTitleHeight + legend_lines * kLegendLineHeight + kGap;
  const int h = options.row_height;
  l.match_row = cv::Rect(l.plot_left, y, l.plot_width, h);
  y += h;
  l.transition_row = cv::Rect(l.plot_left, y, l.plot_width, std::max(12, h / 2));
  y += l.transition_row.height;
  l.head_row = cv::Rect(l.plot_left, y, l.plot_width, h);
  y += h + kGap + 4;
  l.v_row = cv::Rect(l.plot_left, y, l.plot_width, std::max(40, 2 * h));
  y += l.v_row.height;
  l.size = cv::Size(width, y + kAxisHeight);
  return l;
}

// Left edge of target frame t (t = n gives the right edge of the plot).
int FrameX(const PlanTimelineLayout& l, int t) {
  return l.plot_left + static_cast<int>(std::lround(t * l.pixels_per_frame));
}

// The target frame shown in pixel column x of the plot.
int FrameAt(const PlanTimelineLayout& l, int x) {
  const int t = static_cast<int>(std::floor((x - l.plot_left + 0.5) / l.pixels_per_frame));
  return std::clamp(t, 0, l.frames - 1);
}

void FillColumn(cv::Mat* image, int x, const cv::Rect& row, const cv::Scalar& colour) {
  cv::line(*image, {x, row.y}, {x, row.y + row.height - 1}, colour, 1);
}

void DrawLegend(const std::vector<LegendEntry>& entries, cv::Mat* image) {
  const int left = 12, right = image->cols - 12;
  int x = left, y = kTitleHeight;
  for (const LegendEntry& e : entries) {
    const int w = EntryWidth(e);
    if (x > left && x + w > right) x = left, y += kLegendLineHeight;
    const cv::Rect box(x, y + 4, kSwatchWidth, kLegendLineHeight - 8);
    switch (e.swatch) {
      case Swatch::kSolid:
        cv::rectangle(*image, box, e.colour, cv::FILLED);
        break;
      case Swatch::kHatched:
        for (int yy = box.y; yy < box.br().y; ++yy)
          for (int xx = box.x; xx < box.br().x; ++xx)
            image->at<cv::Vec3b>(yy, xx) =
                HatchStripe(xx, yy) ? cv::Vec3b(120, 120, 120) : cv::Vec3b(215, 215, 215);
        break;
      case Swatch::kHoldTick:
        cv::rectangle(*image, box, cv::Scalar(215, 215, 215), cv::FILLED);
        cv::line(*image, {box.x + box.width / 2, box.y}, {box.x + box.width / 2, box.br().y - 1},
                 e.colour, 2);
        break;
      case Swatch::kBracket:
        cv::line(*image, {box.x, box.y + 2}, {box.br().x - 1, box.y + 2}, e.colour, 1);
        cv::line(*image, {box.x, box.y + 2}, {box.x, box.br().y - 1}, e.colour, 1);
        cv::line(*image, {box.br().x - 1, box.y + 2}, {box.br().x - 1, box.br().y - 1}, e.colour,
                 1);
        break;
    }
    PutText(image, e.text, {x + kSwatchWidth + kSwatchGap, y + kLegendLineHeight - 7}, kLabelScale);
    x += w;
  }
}

// Tick step of the frame axis: 1, 2 or 5 x 10^k frames, at least ~70 px apart.
int TickStep(double pixels_per_frame) {
  for (int magnitude = 1;; magnitude *= 10) {
    for (int m : {1, 2, 5}) {
      if (m * magnitude * pixels_per_frame >= 70) return m * magnitude;
    }
  }
}

}  // namespace

PlanTimelineLayout LayoutPlanTimeline(const PlanTimelineOptions& options, const Plan& plan) {
  const Plan& p = plan;
  return Layout(options, p, LegendEntries(Palette(p)));
}

cv::Scalar PlanSourceColour(const Plan& plan, int db_sequence_id, int camera_index) {
  PlanRef ref;
  ref.sequence_id = db_sequence_id, ref.camera_index = camera_index;
  return Palette(plan).Colour(ref);
}

cv::Mat DrawPlanTimeline(const PlanTimelineOptions& options, const Plan& plan) {
  const Plan& p = plan;
  const int n = p.num_frames();
  const Palette palette(p);
  const std::vector<LegendEntry> legend = LegendEntries(palette);
  const PlanTimelineLayout l = Layout(options, p, legend);
  cv::Mat image(l.size, CV_8UC3, kWhite);

  // Title and legend.
  std::string title =
      fmt::format("Retrieval plan: {}   frame-to-sequence : sequence-to-sequence = {}   {}, {}, {}",
                  Count(n, "target frame"), RatioText(p), Count(p.sequences.size(), "sequence"),
                  Count(p.transitions.size(), "transition"), Count(p.NumHolds(), "hold"));
  if (!p.query.empty()) title += "   query " + std::filesystem::path(p.query).filename().string();
  PutText(&image, title, {12, 21}, kTitleScale);
  DrawLegend(legend, &image);

  // Row labels.
  auto row_label = [&](const std::string& text, const cv::Rect& row) {
    const cv::Size size = TextSize(text, kLabelScale);
    PutText(&image, text, {row.x - 8 - size.width, row.y + (row.height + size.height) / 2},
            kLabelScale);
  };
  row_label("match", l.match_row);
  row_label("blend", l.transition_row);
  row_label("head", l.head_row);
  row_label("V", l.v_row);

  // Match row, one pixel column at a time (a column may stand for several frames of a long
  // plan): solid for sequence-to-sequence, hatched for frame-to-sequence.
  const cv::Rect& mr = l.match_row;
  for (int x = mr.x; x < mr.br().x; ++x) {
    const PlanTargetFrame& f = p.frames[FrameAt(l, x)];
    const cv::Scalar colour = palette.Colour(f.match.ref);
    if (f.sequence_to_sequence) {
      FillColumn(&image, x, mr, colour);
      continue;
    }
    const cv::Scalar tint = Mix(colour, kWhite, 0.6);
    for (int y = mr.y; y < mr.br().y; ++y) {
      const cv::Scalar& c = HatchStripe(x, y) ? colour : tint;
      image.at<cv::Vec3b>(y, x) = ToVec3b(c);
    }
  }
  // Sequence bars: a thin white gap between neighbours (which may share a colour), an outline
  // and the sequence index when it fits.
  for (const PlanSequence& s : p.sequences) {
    const int x0 = FrameX(l, s.target_first), x1 = std::max(x0 + 1, FrameX(l, s.target_last + 1));
    const cv::Scalar colour = palette.Colour(s.source);
    cv::rectangle(image, cv::Rect(x0, mr.y, x1 - x0, mr.height), colour * 0.6, 1);
    if (s.target_first > 0) FillColumn(&image, x0, mr, kWhite);
    const std::string label = fmt::format("S{}", s.index);
    const cv::Size size = TextSize(label, kLabelScale);
    if (size.width + 6 <= x1 - x0) {
      PutText(&image, label, {(x0 + x1 - size.width) / 2, mr.y + (mr.height + size.height) / 2},
              kLabelScale, TextColourOn(colour));
    }
  }
  // Hold starts: dark ticks across the match row. Each frame-to-sequence stretch starts with
  // one; a later hold gets one only when it is at least kMinMarkSpacing px wide, so that the many
  // short holds of a long plan leave the hatching visible instead of merging into a black bar.
  for (const auto& [begin, end] : Runs(0, n, [&p](int t) { return p.frames[t].sequence_to_sequence; })) {
    if (p.frames[begin].sequence_to_sequence) continue;
    for (const auto& [b, e] : Runs(begin, end, [&p](int t) { return p.frames[t].hold_start; })) {
      if (b != begin && FrameX(l, e) - FrameX(l, b) < kMinMarkSpacing) continue;
      cv::line(image, {FrameX(l, b), mr.y - 3}, {FrameX(l, b), mr.br().y - 1}, kInk, 2);
    }
  }

  // Transition row: each window filled with the per-frame blend of the match and its partner
  // (a linear ramp between the two sequences when the frames carry no blend), under a bracket
  // whose stem marks the first frame of the new sequence.
  const cv::Rect& tr = l.transition_row;
  int label_end = 0;
  for (const PlanTransition& tn : p.transitions) {
    const int begin = std::clamp(tn.window_begin, 0, n), end = std::clamp(tn.window_end, begin, n);
    if (end <= begin) continue;
    const int x0 = FrameX(l, begin), x1 = std::max(x0 + 1, FrameX(l, end));
    const cv::Scalar from = tn.from >= 0 && tn.from < static_cast<int>(p.sequences.size())
                                ? palette.Colour(p.sequences[tn.from].source)
                                : kUnknownColour;
    const cv::Scalar to = tn.to >= 0 && tn.to < static_cast<int>(p.sequences.size())
                              ? palette.Colour(p.sequences[tn.to].source)
                              : kUnknownColour;
    const cv::Rect fill(x0, tr.y + 4, x1 - x0, tr.height - 6);
    for (int x = x0; x < x1; ++x) {
      const PlanTargetFrame& f = p.frames[FrameAt(l, x)];
      const cv::Scalar c =
          f.transition && f.transition->transition == tn.index
              ? Mix(palette.Colour(f.match.ref), palette.Colour(f.transition->partner),
                    f.transition->partner_weight.value_or(0))
              : Mix(from, to, (x - x0 + 0.5) / (x1 - x0));
      FillColumn(&image, x, fill, c);
    }
    const int top = tr.y + 1;
    cv::line(image, {x0, top}, {x1 - 1, top}, kInk, 1);
    cv::line(image, {x0, top}, {x0, tr.br().y - 2}, kInk, 1);
    cv::line(image, {x1 - 1, top}, {x1 - 1, tr.br().y - 2}, kInk, 1);
    const int x_at = FrameX(l, std::clamp(tn.at, 0, n));
    cv::line(image, {x_at, top}, {x_at, tr.br().y - 1}, kInk, 2);
    // The label right of the bracket, unless it would run into the previous one.
    const std::string label = fmt::format("T{}", tn.index);
    if (x1 + 3 >= label_end) {
      PutText(&image, label, {x1 + 3, tr.br().y - 2}, kSmallScale);
      label_end = x1 + 3 + TextSize(label, kSmallScale).width + 4;
    }
  }

  // Head row: the head source's colour, with a white gap where the source or its hold changes.
  const cv::Rect& hr = l.head_row;
  for (int x = hr.x; x < hr.br().x; ++x) {
    const PlanTargetFrame& f = p.frames[FrameAt(l, x)];
    FillColumn(&image, x, hr, f.head ? palette.Colour(f.head->ref) : cv::Scalar(235, 235, 235));
  }
  // No gap yet: x >= 0, so the first change always gets one.
  int last_gap = -kMinMarkSpacing;
  for (int t = 1; t < n; ++t) {
    const PlanRef none;  // no head source: the same as another frame without one
    const PlanRef& a = Head(p.frames[t - 1]) ? *Head(p.frames[t - 1]) : none;
    const PlanRef& b = Head(p.frames[t]) ? *Head(p.frames[t]) : none;
    if (a.key() == b.key() && std::abs(b.frame - a.frame) <= 1) continue;
    const int x = FrameX(l, t);
    if (x - last_gap < kMinMarkSpacing) continue;  // see the hold ticks
    FillColumn(&image, x, hr, kWhite);
    last_gap = x;
  }

  // V plot of the match, frame-to-sequence frames on a grey background, y from 0 to the top V.
  const cv::Rect& vr = l.v_row;
  for (int x = vr.x; x < vr.br().x; ++x) {
    if (!p.frames[FrameAt(l, x)].sequence_to_sequence) FillColumn(&image, x, vr, cv::Scalar(242, 242, 242));
  }
  // y spans the observed V (not from 0): the dips of frame-to-sequence frames are what matters.
  double v_lo = std::numeric_limits<double>::infinity(), v_hi = -v_lo;
  for (const PlanTargetFrame& f : p.frames) {
    if (std::isfinite(V(f))) v_lo = std::min(v_lo, V(f)), v_hi = std::max(v_hi, V(f));
  }
  if (!(v_lo <= v_hi)) v_lo = 0, v_hi = 1;
  v_lo = std::floor(v_lo), v_hi = std::max(std::ceil(v_hi), v_lo + 1);
  const int v_pad = 4;  // px kept free above and below the curve
  auto v_y = [&](double v) {
    return vr.br().y - 1 - v_pad - (v - v_lo) / (v_hi - v_lo) * (vr.height - 1 - 2 * v_pad);
  };
  for (double q : {0.0, 0.5, 1.0}) {
    if (q == 0.5 && v_hi - v_lo < 4) continue;  // would repeat an integer label
    const double v = v_lo + q * (v_hi - v_lo);
    const int y = static_cast<int>(std::lround(v_y(v)));
    cv::line(image, {vr.x, y}, {vr.br().x - 1, y}, kGrid, 1);
    const std::string label = fmt::format("{:.0f}", v);
    const cv::Size size = TextSize(label, kSmallScale);
    PutText(&image, label, {vr.br().x + 4, y + size.height / 2}, kSmallScale);
  }
  constexpr int kShift = 3;  // sub-pixel precision for cv::line
  auto v_point = [&](int t) {
    const double x = l.plot_left + (t + 0.5) * l.pixels_per_frame;
    const double y = v_y(V(p.frames[t]));
    return cv::Point(static_cast<int>(std::lround(x * (1 << kShift))),
                     static_cast<int>(std::lround(y * (1 << kShift))));
  };
  const cv::Scalar v_colour(140, 70, 20);
  for (int t = 0; t < n; ++t) {
    if (!std::isfinite(V(p.frames[t]))) continue;
    if (t + 1 < n && std::isfinite(V(p.frames[t + 1]))) {
      cv::line(image, v_point(t), v_point(t + 1), v_colour, 1, cv::LINE_AA, kShift);
    }
    if (l.pixels_per_frame >= 8 || n == 1) {
      cv::circle(image, v_point(t), 2 << kShift, v_colour, cv::FILLED, cv::LINE_AA, kShift);
    }
  }
  cv::rectangle(image, vr, cv::Scalar(170, 170, 170), 1);

  // Frame axis under the V plot, with tick marks above the match row as well.
  const int step = TickStep(l.pixels_per_frame);
  const int axis_y = vr.br().y;
  for (int t = 0; t < n; t += step) {
    const int x = l.FrameCentreX(t);
    cv::line(image, {x, axis_y}, {x, axis_y + 5}, kInk, 1);
    cv::line(image, {x, mr.y - 8}, {x, mr.y - 4}, kInk, 1);
    const std::string label = fmt::format("{}", t);
    const cv::Size size = TextSize(label, kSmallScale);
    PutText(&image, label, {x - size.width / 2, axis_y + 8 + size.height}, kSmallScale);
  }
  const std::string axis_title = "target frame";
  const cv::Size size = TextSize(axis_title, kSmallScale);
  PutText(&image, axis_title, {vr.br().x - size.width, l.size.height - 4}, kSmallScale);
  return image;
}

void WritePlanTimeline(const PlanTimelineOptions& options, const Plan& plan,
                       const std::filesystem::path& path) {
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".png" && extension != ".jpg" && extension != ".jpeg")
    throw InputError(path.string(), "", "a .png or .jpg file name expected");
  cv::Mat image;
  try {
    image = DrawPlanTimeline(options, plan);
  } catch (const InputError& e) {
    throw InputError(path.string(), "", e.what());
  }
  std::vector<uint8_t> bytes;
  if (!cv::imencode(extension, image, bytes))
    throw InputError(path.string(), "", "cannot encode the timeline image");
  WriteBytesAtomically(path,
                       std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace vbc
