#include "vbc/eval/detail.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <limits>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

int BlurRadius(const DetailOptions& options) {
  return static_cast<int>(std::ceil(3 * options.blur_sigma_px));
}

}  // namespace

void DetailOptions::Check() const {
  if (!(blur_sigma_px > 0) || !std::isfinite(blur_sigma_px) || blur_sigma_px > 100)
    VBC_THROW_INPUT("detail.blur_sigma_px = {}: must be in (0, 100]", blur_sigma_px);
  if (erosion_px < 0) VBC_THROW_INPUT("detail.erosion_px = {}: must be >= 0", erosion_px);
}

cv::Mat DetailRegion(const DetailOptions& options, const cv::Mat& truth_mask) {
  VBC_CHECK_EQ(truth_mask.type(), CV_8UC1);
  cv::Mat region = truth_mask > 0;
  if (options.erosion_px > 0) {
    const int d = 2 * options.erosion_px + 1;
    cv::erode(region, region, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(d, d)),
              cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  }
  return region;
}

double MeanDetail(const DetailOptions& options, const cv::Mat& bgr, const cv::Mat& region) {
  VBC_CHECK_EQ(bgr.type(), CV_8UC3);
  VBC_CHECK_EQ(region.type(), CV_8UC1);
  VBC_CHECK(bgr.size() == region.size());
  const cv::Rect box = cv::boundingRect(region);
  if (box.empty()) return kNaN;
  // The box grown by the blur's and the Laplacian's reach: its pixels see what they would see in
  // the whole image (the crop's own borders are farther from them than the filters reach).
  const int r = BlurRadius(options) + 1;
  const cv::Rect grown =
      cv::Rect(box.x - r, box.y - r, box.width + 2 * r, box.height + 2 * r) & cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat colour, grey;
  bgr(grown).convertTo(colour, CV_32FC3);
  cv::transform(colour, grey, cv::Matx13f(0.114f, 0.587f, 0.299f));  // BGR -> BT.601 luma
  const int k = 2 * BlurRadius(options) + 1;
  cv::GaussianBlur(grey, grey, cv::Size(k, k), options.blur_sigma_px, options.blur_sigma_px,
                   cv::BORDER_REFLECT_101);
  cv::Mat laplacian;
  cv::Laplacian(grey, laplacian, CV_32F, 1, 1, 0, cv::BORDER_REFLECT_101);
  return cv::mean(cv::abs(laplacian), region(grown))[0];
}

double DetailRatio(const DetailOptions& options, const cv::Mat& result, const cv::Mat& truth,
                   const cv::Mat& region) {
  const double truth_detail = MeanDetail(options, truth, region);
  if (!(truth_detail > 0)) return kNaN;
  return MeanDetail(options, result, region) / truth_detail;
}

}  // namespace vbc
