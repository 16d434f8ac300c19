#include "vbc/synthesis/detail_transfer.h"

#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc::synthesis {

void KeepDetail(const cv::Mat& sharp, const cv::Mat& region, const cv::Rect& box, double sigma_px, cv::Mat* average) {
  if (sigma_px <= 0) return;
  VBC_CHECK(sharp.type() == CV_8UC3 && average->type() == CV_8UC3 && region.type() == CV_8UC1);
  VBC_CHECK(sharp.size() == average->size() && region.size() == average->size());
  // OpenCV's own kernel size for this sigma on float images, made explicit: the box grown by its
  // radius holds every pixel a region pixel's low-pass reaches, so working in it gives what the
  // whole image would.
  const int ksize = cvRound(sigma_px * 8 + 1) | 1;
  const int reach = ksize / 2;
  const cv::Rect all(0, 0, average->cols, average->rows);
  const cv::Rect r = cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach, box.height + 2 * reach) & all;
  if (r.empty()) return;
  const cv::Mat outside = region(r) == 0;
  cv::Mat weight(r.size(), CV_32F, cv::Scalar(1)), a, s;
  weight.setTo(0, outside);
  (*average)(r).convertTo(a, CV_32FC3);
  sharp(r).convertTo(s, CV_32FC3);
  cv::Mat difference = a - s;
  difference.setTo(cv::Scalar::all(0), outside);
  cv::Mat low, norm;
  cv::GaussianBlur(difference, low, cv::Size(ksize, ksize), sigma_px, sigma_px, cv::BORDER_CONSTANT);
  cv::GaussianBlur(weight, norm, cv::Size(ksize, ksize), sigma_px, sigma_px, cv::BORDER_CONSTANT);
  for (int y = 0; y < r.height; ++y) {
    const uint8_t* in = region.ptr<uint8_t>(r.y + y) + r.x;
    const cv::Vec3f* lo = low.ptr<cv::Vec3f>(y);
    const float* n = norm.ptr<float>(y);
    const cv::Vec3b* sh = sharp.ptr<cv::Vec3b>(r.y + y) + r.x;
    cv::Vec3b* out = average->ptr<cv::Vec3b>(r.y + y) + r.x;
    for (int x = 0; x < r.width; ++x) {
      if (!in[x] || n[x] <= 1e-6f) continue;
      const cv::Vec3f v = cv::Vec3f(sh[x][0], sh[x][1], sh[x][2]) + lo[x] / n[x];
      out[x] = cv::Vec3b(cv::saturate_cast<uint8_t>(v[0]), cv::saturate_cast<uint8_t>(v[1]), cv::saturate_cast<uint8_t>(v[2]));
    }
  }
}

}  // namespace vbc::synthesis
