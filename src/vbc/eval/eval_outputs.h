// What `vbc eval` writes (evaluate.h says the formats): the per-frame CSV and the metrics plot;
// EvalSummaryJson and EvalSummaryText (declared in evaluate.h) are defined beside them.
#pragma once

#include <opencv2/core.hpp>

#include <string>

#include "vbc/eval/evaluate.h"

namespace vbc {

// per_frame_<mode>.csv: the header line and one row per frame, empty cells for NaN.
std::string PerFrameCsv(const ModeSummary& mode);

// metrics.png: a panel per per-frame metric, a line per mode.
cv::Mat MetricsPlot(const PlotOptions& options, double psnr_cap_db, const EvalSummary& summary);

}  // namespace vbc
