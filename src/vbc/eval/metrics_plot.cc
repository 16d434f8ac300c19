#include "vbc/eval/metrics_plot.h"

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTickFontScale = 0.38;
constexpr double kTitleFontScale = 0.5;
constexpr int kLegendHeight = 30;
// Panel margins around the axes rectangle, pixels.
constexpr int kMarginLeft = 62, kMarginRight = 14, kMarginTop = 26, kMarginBottom = 36;

// Tableau-like palette, BGR.
const std::array<cv::Scalar, 8> kPalette = {
    cv::Scalar(180, 119, 31), cv::Scalar(14, 127, 255), cv::Scalar(44, 160, 44),
    cv::Scalar(40, 39, 214),  cv::Scalar(189, 103, 148), cv::Scalar(75, 86, 140),
    cv::Scalar(194, 119, 227), cv::Scalar(34, 189, 188)};

cv::Scalar SeriesColour(size_t i) { return kPalette[i % kPalette.size()]; }

// Decimals that show ticks `step` apart distinctly.
int TickDecimals(double step) {
  return std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
}

void PutText(cv::Mat* image, const std::string& text, cv::Point origin, double scale,
             const cv::Scalar& colour = cv::Scalar(0, 0, 0)) {
  cv::putText(*image, text, origin, kFont, scale, colour, 1, cv::LINE_AA);
}

cv::Size TextSize(const std::string& text, double scale) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, scale, 1, &baseline);
}

// Draws one panel into `canvas` (the panel's own sub-image).
void DrawPanel(const PlotPanel& panel, cv::Mat canvas) {
  const cv::Rect axes(kMarginLeft, kMarginTop, canvas.cols - kMarginLeft - kMarginRight,
                      canvas.rows - kMarginTop - kMarginBottom);
  // Data ranges: x over frames, y over the finite values (padded; flat data gets ±1).
  size_t frames = 0;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool above_ceiling = false;
  for (const PlotSeries& s : panel.series) {
    frames = std::max(frames, s.values.size());
    for (double v : s.values) {
      if (!std::isfinite(v)) continue;
      if (v >= panel.y_ceiling) {
        above_ceiling = true;
        continue;
      }
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi) && above_ceiling) lo = hi = panel.y_ceiling;  // Only ceiling values.
  if (!(lo <= hi)) lo = 0, hi = 1;
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(1e-3, 0.05 * std::abs(hi));
    lo -= pad, hi += pad;
  } else {
    const double pad = 0.05 * (hi - lo);
    lo -= pad, hi += pad;
  }
  // Values above the ceiling get a band of their own at the top, labelled ">= ceiling".
  const bool ceiling_band = above_ceiling && hi < panel.y_ceiling;
  if (ceiling_band) hi += 0.12 * (hi - lo);
  const double x_max = std::max<double>(1, static_cast<double>(frames) - 1);
  auto to_pixel = [&](double x, double y) {
    y = std::min(y, hi);  // Values above the ceiling sit on the top edge.
    return cv::Point2d(axes.x + x / x_max * axes.width,
                       axes.y + axes.height - (y - lo) / (hi - lo) * axes.height);
  };

  // Grid and tick labels.
  const cv::Scalar grid(225, 225, 225), ink(0, 0, 0);
  const std::vector<double> y_ticks = NiceTicks(lo, hi, 5);
  const int y_decimals = y_ticks.size() > 1 ? TickDecimals(y_ticks[1] - y_ticks[0]) : 2;
  for (double t : y_ticks) {
    const int y = static_cast<int>(std::lround(to_pixel(0, t).y));
    if (ceiling_band && y < axes.y + 12) continue;  // Leave the top to the ceiling label.
    cv::line(canvas, {axes.x, y}, {axes.x + axes.width, y}, grid, 1);
    cv::line(canvas, {axes.x - 4, y}, {axes.x, y}, ink, 1);
    const std::string label = fmt::format("{:.{}f}", t, y_decimals);
    const cv::Size size = TextSize(label, kTickFontScale);
    PutText(&canvas, label, {axes.x - 7 - size.width, y + size.height / 2}, kTickFontScale);
  }
  for (double t : NiceTicks(0, x_max, 8)) {
    if (t != std::floor(t)) continue;  // Frames are integers.
    const int x = static_cast<int>(std::lround(to_pixel(t, lo).x));
    cv::line(canvas, {x, axes.y}, {x, axes.y + axes.height}, grid, 1);
    cv::line(canvas, {x, axes.y + axes.height}, {x, axes.y + axes.height + 4}, ink, 1);
    const std::string label = fmt::format("{}", static_cast<int64_t>(t));
    const cv::Size size = TextSize(label, kTickFontScale);
    PutText(&canvas, label, {x - size.width / 2, axes.y + axes.height + 8 + size.height},
            kTickFontScale);
  }
  cv::rectangle(canvas, axes, ink, 1);
  if (ceiling_band) {
    const std::string label = fmt::format(">={:g}", panel.y_ceiling);
    const cv::Size size = TextSize(label, kTickFontScale);
    PutText(&canvas, label, {axes.x - 7 - size.width, axes.y + size.height / 2}, kTickFontScale);
  }
  PutText(&canvas, panel.title, {axes.x, kMarginTop - 8}, kTitleFontScale);
  const cv::Size frame_size = TextSize("frame", kTickFontScale);
  PutText(&canvas, "frame", {axes.x + axes.width - frame_size.width, canvas.rows - 4},
          kTickFontScale);

  // Curves: segments between consecutive finite values; isolated points as dots.
  constexpr int kShift = 4;  // Sub-pixel precision for cv::line.
  auto fixed = [&](cv::Point2d p) {
    return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))),
                     static_cast<int>(std::lround(p.y * (1 << kShift))));
  };
  for (size_t s = 0; s < panel.series.size(); ++s) {
    const std::vector<double>& v = panel.series[s].values;
    const cv::Scalar colour = SeriesColour(s);
    for (size_t i = 0; i < v.size(); ++i) {
      if (!std::isfinite(v[i])) continue;
      const cv::Point2d p = to_pixel(static_cast<double>(i), v[i]);
      const bool next = i + 1 < v.size() && std::isfinite(v[i + 1]);
      const bool prev = i > 0 && std::isfinite(v[i - 1]);
      if (next) {
        cv::line(canvas, fixed(p), fixed(to_pixel(static_cast<double>(i + 1), v[i + 1])),
                 colour, 2, cv::LINE_AA, kShift);
      } else if (!prev) {
        cv::circle(canvas, fixed(p), 3 << kShift, colour, cv::FILLED, cv::LINE_AA, kShift);
      }
    }
  }
}

// Legend strip: a short line in the series colour and its name, left to right.
void DrawLegend(const std::vector<std::string>& names, cv::Mat canvas) {
  int x = kMarginLeft;
  const int y = canvas.rows / 2;
  for (size_t i = 0; i < names.size(); ++i) {
    cv::line(canvas, {x, y}, {x + 24, y}, SeriesColour(i), 3, cv::LINE_AA);
    x += 30;
    const cv::Size size = TextSize(names[i], kTitleFontScale);
    PutText(&canvas, names[i], {x, y + size.height / 2}, kTitleFontScale);
    x += size.width + 24;
  }
}

}  // namespace

void PlotOptions::Check() const {
  if (panel_width < 200) VBC_THROW_INPUT("panel_width = {}: must be >= 200", panel_width);
  if (panel_height < 150) VBC_THROW_INPUT("panel_height = {}: must be >= 150", panel_height);
  if (columns < 1) VBC_THROW_INPUT("columns = {}: must be >= 1", columns);
}

std::vector<double> NiceTicks(double lo, double hi, int target) {
  VBC_CHECK(lo < hi);
  VBC_CHECK(target >= 1);
  const double raw = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * magnitude;
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  }
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; k += 1) {
    ticks.push_back(std::abs(k) < 0.5 ? 0.0 : k * step);
  }
  return ticks;
}

cv::Mat PlotCurves(const PlotOptions& options, const std::vector<PlotPanel>& panels) {
  options.Check();
  VBC_CHECK(!panels.empty());
  const int columns = std::min<int>(options.columns, static_cast<int>(panels.size()));
  const int rows = (static_cast<int>(panels.size()) + columns - 1) / columns;
  cv::Mat image(kLegendHeight + rows * options.panel_height, columns * options.panel_width,
                CV_8UC3, cv::Scalar(255, 255, 255));
  std::vector<std::string> names;
  for (const PlotSeries& s : panels.front().series) names.push_back(s.name);
  DrawLegend(names, image(cv::Rect(0, 0, image.cols, kLegendHeight)));
  for (size_t p = 0; p < panels.size(); ++p) {
    const int col = static_cast<int>(p) % columns, row = static_cast<int>(p) / columns;
    DrawPanel(panels[p], image(cv::Rect(col * options.panel_width,
                                        kLegendHeight + row * options.panel_height,
                                        options.panel_width, options.panel_height)));
  }
  return image;
}

}  // namespace vbc
