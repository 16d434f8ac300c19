#include "vbc/synthesis/nearest_pixel.h"

#include <vector>

#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc {

cv::Mat NearestSourcePixel(const cv::Mat& source, cv::Mat* distance) {
  VBC_CHECK_EQ(source.type(), CV_8UC1);
  const int w = source.cols, h = source.rows;
  const cv::Mat elsewhere = source == 0;
  cv::Mat dist, labels;
  cv::distanceTransform(elsewhere, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // DIST_LABEL_PIXEL labels every source pixel on its own; the others take their nearest's label.
  std::vector<cv::Point> label_pixel(static_cast<size_t>(w) * h + 1, cv::Point(-1, -1));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (!elsewhere.at<uint8_t>(y, x)) label_pixel[labels.at<int>(y, x)] = cv::Point(x, y);
    }
  }
  cv::Mat nearest(h, w, CV_32SC2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const cv::Point p = label_pixel[labels.at<int>(y, x)];
      nearest.at<cv::Vec2i>(y, x) = cv::Vec2i(p.x, p.y);
    }
  }
  if (distance) *distance = dist;
  return nearest;
}

}  // namespace vbc
