#include "vbc/tracking/mask_field.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc {

MaskField MakeMaskField(const cv::Mat& mask, int contour_stride) {
  VBC_CHECK(mask.type() == CV_8UC1);
  VBC_CHECK(contour_stride >= 1);
  MaskField field;
  field.width = mask.cols;
  field.height = mask.rows;
  cv::Mat actor;
  cv::threshold(mask, actor, 127, 255, cv::THRESH_BINARY);
  field.area = cv::countNonZero(actor);
  if (field.area == 0) return field;
  const cv::Moments m = cv::moments(actor, /*binaryImage=*/true);
  field.centroid = Vec2d(m.m10 / m.m00, m.m01 / m.m00);

  // Distance to the actor (outside) and to the background (inside).
  cv::Mat background = 255 - actor;
  cv::Mat inside;
  cv::distanceTransform(background, field.outside, cv::DIST_L2, cv::DIST_MASK_5);
  cv::distanceTransform(actor, inside, cv::DIST_L2, cv::DIST_MASK_5);
  // Signed distance to the outline, which runs half a pixel beyond the actor's pixels.
  field.signed_distance = field.outside - inside;
  field.signed_distance += 0.5f;

  // Outline samples: the outer contours' pixels, every contour_stride-th.
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(actor, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const auto& c : contours) {
    if (c.size() < 8) continue;  // specks
    for (size_t i = 0; i < c.size(); i += contour_stride) field.contour.emplace_back(c[i].x, c[i].y);
  }
  return field;
}

double SampleField(const cv::Mat& field, const Vec2d& pixel, Vec2d* gradient) {
  const int w = field.cols, h = field.rows;
  const double x = std::clamp(pixel.x(), 0.0, w - 1.0);
  const double y = std::clamp(pixel.y(), 0.0, h - 1.0);
  const int x0 = std::min(static_cast<int>(x), w - 2), y0 = std::min(static_cast<int>(y), h - 2);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = field.ptr<float>(y0);
  const float* r1 = field.ptr<float>(y0 + 1);
  const double v00 = r0[x0], v10 = r0[x0 + 1], v01 = r1[x0], v11 = r1[x0 + 1];
  double value = (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
  Vec2d g((1 - fy) * (v10 - v00) + fy * (v11 - v01), (1 - fx) * (v01 - v00) + fx * (v11 - v10));
  // Beyond the border: add the distance to it, pointing outward.
  const Vec2d beyond(pixel.x() - x, pixel.y() - y);
  const double out = beyond.norm();
  if (out > 0) {
    value += out;
    g = beyond / out;
  }
  if (gradient != nullptr) *gradient = g;
  return value;
}

}  // namespace vbc
