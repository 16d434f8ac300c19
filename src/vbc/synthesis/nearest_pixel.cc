#include "vbc/synthesis/nearest_pixel.h"

#include <algorithm>
#include <array>
#include <climits>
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

void FillFromNearestOfSameLabel(const cv::Mat& valid, const cv::Mat& missing, const cv::Mat& labels, cv::Mat* image) {
  VBC_CHECK(valid.type() == CV_8UC1 && missing.type() == CV_8UC1 && labels.type() == CV_8UC1 && image->type() == CV_8UC3);
  VBC_CHECK(valid.size() == missing.size() && labels.size() == missing.size() && image->size() == missing.size());
  // Per label, the box of its missing and valid pixels: each label's search stays within it (a
  // body part's box is a small part of the actor's).
  struct Box { int x0 = INT_MAX, y0 = INT_MAX, x1 = -1, y1 = -1; bool missing = false, valid = false; };
  std::array<Box, 256> boxes;
  for (int y = 0; y < missing.rows; ++y) {
    for (int x = 0; x < missing.cols; ++x) {
      const bool m = missing.at<uint8_t>(y, x) != 0, v = valid.at<uint8_t>(y, x) != 0;
      if (!m && !v) continue;
      Box& b = boxes[labels.at<uint8_t>(y, x)];
      b.x0 = std::min(b.x0, x), b.y0 = std::min(b.y0, y), b.x1 = std::max(b.x1, x), b.y1 = std::max(b.y1, y);
      b.missing |= m, b.valid |= v;
    }
  }
  cv::Mat any;  // the nearest valid pixel of any label, computed when first needed
  for (int k = 0; k < 256; ++k) {
    const Box& b = boxes[k];
    if (!b.missing) continue;
    cv::Rect r(0, 0, missing.cols, missing.rows);
    cv::Mat nearest;
    if (b.valid) {
      r = cv::Rect(b.x0, b.y0, b.x1 - b.x0 + 1, b.y1 - b.y0 + 1);
      nearest = NearestSourcePixel(valid(r) & (labels(r) == k));
    } else {
      if (any.empty()) any = NearestSourcePixel(valid);
      nearest = any;
    }
    for (int y = 0; y < r.height; ++y) {
      for (int x = 0; x < r.width; ++x) {
        if (!missing.at<uint8_t>(r.y + y, r.x + x) || labels.at<uint8_t>(r.y + y, r.x + x) != k) continue;
        const cv::Vec2i q = nearest.at<cv::Vec2i>(y, x);
        if (q[0] >= 0) image->at<cv::Vec3b>(r.y + y, r.x + x) = image->at<cv::Vec3b>(r.y + q[1], r.x + q[0]);
      }
    }
  }
}

}  // namespace vbc
