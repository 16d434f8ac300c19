// Images of the report's frame strips (report.h): the crop around the actor, error heat maps with
// their colour scale, the ground truth over its backdrop plate.
//
// Conventions: colour images CV_8UC3 (BGR), masks and regions CV_8UC1 (> 0 = inside), 8-bit units.
#pragma once

#include <opencv2/core.hpp>

#include <filesystem>
#include <vector>

namespace vbc {

// The bounding box of the union of the masks, grown on every side by padding_fraction × its
// longer side (and at least 4 px), clipped to the image. The whole image when every mask is empty.
cv::Rect ActorCrop(const std::vector<cv::Mat>& masks, cv::Size image_size, double padding_fraction);

// Per-pixel error max over channels |result − truth|, mapped through cv::COLORMAP_INFERNO with
// 0 -> black and >= max_error -> yellow-white; pixels outside `region` (the metrics' actor region)
// are flat grey (kOutsideRegionGrey) since no metric looks at them. max_error > 0.
cv::Mat ErrorHeatMap(const cv::Mat& result_bgr, const cv::Mat& truth_bgr, const cv::Mat& region,
                     double max_error);
constexpr int kOutsideRegionGrey = 200;

// The heat map's colour scale as a horizontal bar (left = 0, right = max_error), width × height.
cv::Mat HeatMapLegend(int width, int height);

// Reads an RGBA (or RGB/grey) frame for display: RGBA is composited over `backdrop` when it is
// non-empty (the studio plate of the same size), else over white; RGB is returned as stored.
// InputError naming the file when it cannot be decoded.
cv::Mat ReadDisplayFrame(const std::filesystem::path& file, const cv::Mat& backdrop);

// Scales `image` (INTER_AREA when shrinking) so that its height is `height` pixels.
cv::Mat ResizeToHeight(const cv::Mat& image, int height);

}  // namespace vbc
