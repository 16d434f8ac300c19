#include "vbc/report/report_images.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc {

cv::Rect ActorCrop(const std::vector<cv::Mat>& masks, cv::Size image_size,
                   double padding_fraction) {
  cv::Rect box;
  for (const cv::Mat& mask : masks) {
    if (mask.empty()) continue;
    VBC_CHECK(mask.size() == image_size);
    const cv::Rect r = cv::boundingRect(mask);
    if (r.area() == 0) continue;
    box = box.area() == 0 ? r : (box | r);
  }
  const cv::Rect whole(0, 0, image_size.width, image_size.height);
  if (box.area() == 0) return whole;
  const int pad = std::max(4, static_cast<int>(padding_fraction * std::max(box.width, box.height)));
  box.x -= pad, box.y -= pad, box.width += 2 * pad, box.height += 2 * pad;
  return box & whole;
}

cv::Mat ErrorHeatMap(const cv::Mat& result_bgr, const cv::Mat& truth_bgr, const cv::Mat& region,
                     double max_error) {
  VBC_CHECK(result_bgr.size() == truth_bgr.size() && region.size() == truth_bgr.size());
  VBC_CHECK(result_bgr.type() == CV_8UC3 && truth_bgr.type() == CV_8UC3 && max_error > 0);
  // Largest channel difference, scaled so that max_error reaches the top of the colour map.
  cv::Mat diff;
  cv::absdiff(result_bgr, truth_bgr, diff);
  std::vector<cv::Mat> channels;
  cv::split(diff, channels);
  cv::Mat error = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat scaled;
  error.convertTo(scaled, CV_8UC1, 255.0 / max_error);
  cv::Mat heat;
  cv::applyColorMap(scaled, heat, cv::COLORMAP_INFERNO);
  // Not evaluated: flat grey.
  cv::Mat outside = region == 0;
  heat.setTo(cv::Scalar::all(kOutsideRegionGrey), outside);
  return heat;
}

cv::Mat HeatMapLegend(int width, int height) {
  VBC_CHECK(width > 1 && height > 0);
  cv::Mat ramp(height, width, CV_8UC1);
  for (int x = 0; x < width; ++x)
    ramp.col(x).setTo(cv::Scalar(static_cast<double>(x) * 255.0 / (width - 1)));
  cv::Mat legend;
  cv::applyColorMap(ramp, legend, cv::COLORMAP_INFERNO);
  return legend;
}

cv::Mat ReadDisplayFrame(const std::filesystem::path& file, const cv::Mat& backdrop) {
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(file.string(), "", "cannot decode the image");
  if (image.depth() == CV_16U) image.convertTo(image, CV_8U, 1.0 / 257);
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (image.channels() == 3) return image;
  // RGBA: colour × alpha + plate × (1 − alpha).
  cv::Mat plate;
  if (!backdrop.empty() && backdrop.size() == image.size()) {
    plate = backdrop;
    if (plate.channels() == 4) cv::cvtColor(plate, plate, cv::COLOR_BGRA2BGR);
    if (plate.channels() == 1) cv::cvtColor(plate, plate, cv::COLOR_GRAY2BGR);
  } else {
    plate = cv::Mat(image.size(), CV_8UC3, cv::Scalar::all(255));
  }
  std::vector<cv::Mat> ch;
  cv::split(image, ch);
  cv::Mat alpha, colour, plate_f;
  ch[3].convertTo(alpha, CV_32F, 1.0 / 255);
  cv::merge(std::vector<cv::Mat>{alpha, alpha, alpha}, alpha);
  cv::merge(std::vector<cv::Mat>{ch[0], ch[1], ch[2]}, colour);
  colour.convertTo(colour, CV_32FC3);
  plate.convertTo(plate_f, CV_32FC3);
  cv::Mat out = colour.mul(alpha) + plate_f.mul(cv::Scalar::all(1.0) - alpha);
  out.convertTo(out, CV_8UC3);
  return out;
}

cv::Mat ResizeToHeight(const cv::Mat& image, int height) {
  VBC_CHECK(!image.empty() && height > 0);
  if (image.rows == height) return image;
  const int width = std::max(1, static_cast<int>(std::lround(image.cols * double(height) / image.rows)));
  cv::Mat out;
  cv::resize(image, out, cv::Size(width, height), 0, 0,
             height < image.rows ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

}  // namespace vbc
