// Plot of per-frame metric curves (metrics.png of `vbc eval`): a grid of panels, one per metric,
// one coloured line per mode, axes with tick labels, a legend above the panels. Drawn with
// OpenCV's cv::line / cv::putText; no plotting library.
#pragma once

#include <opencv2/core.hpp>

#include <limits>
#include <string>
#include <vector>

namespace vbc {

// One curve: values[i] is the value at frame i; NaN leaves a gap.
struct PlotSeries {
  std::string name;
  std::vector<double> values;
};

// One panel: same series names and colours in every panel of a plot.
struct PlotPanel {
  std::string title;  // e.g. "PSNR [dB]".
  std::vector<PlotSeries> series;
  // Values >= y_ceiling (e.g. capped PSNRs) do not widen the y axis: they are drawn on its top
  // edge, so that the other values keep their resolution. Infinity = no ceiling.
  double y_ceiling = std::numeric_limits<double>::infinity();
};

struct PlotOptions {
  // Size of one panel, pixels; >= 200 × 150.
  int panel_width = 560;
  int panel_height = 300;
  // Panels per row; >= 1.
  int columns = 2;

  // Throws InputError naming the field, its value and the rule it breaks.
  void Check() const;
};

// "Nice" tick positions (steps of 1, 2 or 5 × 10^k) covering [lo, hi], about `target` of them.
std::vector<double> NiceTicks(double lo, double hi, int target);

// Renders the panels, CV_8UC3 on white. Series i has the same colour in every panel.
cv::Mat PlotCurves(const PlotOptions& options, const std::vector<PlotPanel>& panels);

}  // namespace vbc
