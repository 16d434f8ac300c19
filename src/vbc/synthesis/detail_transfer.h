// Averages without all of their blur (issue 25 item 5). Full mode's temporal filter averages each
// frame with its neighbours along the query surface: what the sources get wrong differently (a
// seam, a tremble) cancels, but so does the fine texture the frames do not have at exactly the
// same pixel (on the demo the face loses its eyes and mouth). The split keeps the average's low
// frequencies and the frame's own high frequencies:
//
//   result = sharp + G_sigma * (average - sharp)
//
// with G_sigma a Gaussian low-pass normalized over the region (pixels outside it neither give nor
// take). TemporalFilterOptions::detail_px turns it on; what it costs and gives is in
// docs/results.md ("Sharp full mode").
#pragma once

#include <opencv2/core.hpp>

namespace vbc::synthesis {

// Over `region` (CV_8UC1, non-zero = in) within `box`, `average` (CV_8UC3, in/out) becomes `sharp`
// (CV_8UC3, same size) plus the low-passed difference average - sharp (Gaussian of `sigma_px`,
// normalized over the region). Pixels outside the region are left as they are; sigma_px <= 0
// leaves `average` unchanged.
void KeepDetail(const cv::Mat& sharp, const cv::Mat& region, const cv::Rect& box, double sigma_px, cv::Mat* average);

}  // namespace vbc::synthesis
