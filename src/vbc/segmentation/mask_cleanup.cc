#include "vbc/segmentation/mask_cleanup.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc {

void CleanupOptions::Check() const {
  auto bad = [](const char* field, double value, const char* rule) {
    throw InputError("", fmt::format("CleanupOptions::{}", field), fmt::format("{} must be {}", value, rule));
  };
  if (!(min_component_area >= 0 && min_component_area < 1)) bad("min_component_area", min_component_area, "in [0, 1)");
  if (!(min_component_of_largest >= 0 && min_component_of_largest <= 1))
    bad("min_component_of_largest", min_component_of_largest, "in [0, 1]");
  if (!(max_hole_area >= 0 && max_hole_area < 1)) bad("max_hole_area", max_hole_area, "in [0, 1)");
}

namespace {

// Keeps the components of `binary` for which keep(area, touches_border) holds; 0/255 out.
template <typename Keep>
cv::Mat KeepComponents(const cv::Mat& binary, int connectivity, Keep keep) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, connectivity, CV_32S);
  std::vector<uint8_t> kept(n, 0);
  for (int i = 1; i < n; ++i) {
    const int left = stats.at<int>(i, cv::CC_STAT_LEFT), top = stats.at<int>(i, cv::CC_STAT_TOP);
    const bool border = left == 0 || top == 0 || left + stats.at<int>(i, cv::CC_STAT_WIDTH) == binary.cols ||
                        top + stats.at<int>(i, cv::CC_STAT_HEIGHT) == binary.rows;
    kept[i] = keep(stats.at<int>(i, cv::CC_STAT_AREA), border) ? 255 : 0;
  }
  cv::Mat out(binary.size(), CV_8UC1);
  for (int y = 0; y < binary.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uint8_t* o = out.ptr<uint8_t>(y);
    for (int x = 0; x < binary.cols; ++x) o[x] = kept[l[x]];
  }
  return out;
}

}  // namespace

cv::Mat CleanMask(const CleanupOptions& options, const cv::Mat& mask) {
  options.Check();
  VBC_CHECK(mask.type() == CV_8UC1);
  const double image_area = static_cast<double>(mask.total());
  cv::Mat foreground = mask != 0;

  // Specks: regions too small for the image or beside the largest one.
  int largest = 0;
  {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(foreground, labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i < n; ++i) largest = std::max(largest, stats.at<int>(i, cv::CC_STAT_AREA));
  }
  const double min_area = std::max(options.min_component_area * image_area, options.min_component_of_largest * largest);
  foreground = KeepComponents(foreground, 8, [&](int area, bool) { return area >= min_area; });

  // Pinholes: small background regions enclosed by the actor (not touching the image border).
  // 4-connected background is the dual of 8-connected foreground.
  cv::Mat background = foreground == 0;
  const double max_hole = options.max_hole_area * image_area;
  const cv::Mat holes = KeepComponents(background, 4, [&](int area, bool border) { return !border && area < max_hole; });
  foreground.setTo(255, holes);
  return foreground;
}

}  // namespace vbc
