#include "vbc/segmentation/segment_view.h"

#include <opencv2/core.hpp>

#include "vbc/util/exception.h"

namespace vbc {

void SegmentationOptions::Check() const {
  subtraction.Check();
  cleanup.Check();
  prior.Check();
}

ViewSegmentation SegmentView(const SegmentationOptions& options, const cv::Mat& image,
                             const cv::Mat& plate, const cv::Mat& prior) {
  options.Check();
  if (prior.empty()) return SegmentView(options, image, plate, static_cast<const ShapePrior*>(nullptr));
  if (prior.type() != CV_8UC1 || prior.size() != image.size())
    throw InputError("", "segmentation prior", "must be an 8-bit single-channel mask of the image's size");
  const ShapePrior bands = MeshShapePrior(options.prior, prior);
  return SegmentView(options, image, plate, &bands);
}

ViewSegmentation SegmentView(const SegmentationOptions& options, const cv::Mat& image,
                             const cv::Mat& plate, const ShapePrior* prior) {
  options.Check();
  const auto fits = [&](const cv::Mat& m) { return m.type() == CV_8UC1 && m.size() == image.size(); };
  if (prior != nullptr && !(fits(prior->sure) && fits(prior->possible) && (prior->unknown_plate.empty() || fits(prior->unknown_plate))))
    throw InputError("", "segmentation prior", "its masks must be 8-bit single-channel masks of the image's size");
  ViewSegmentation out;
  const SubtractionResult subtraction = SubtractBackground(options.subtraction, image, plate);
  out.noise_sigma = subtraction.noise_sigma;
  out.shadow_pixels = cv::countNonZero(subtraction.shadow);
  cv::Mat mask = CleanMask(options.cleanup, subtraction.foreground);
  if (prior != nullptr) {
    mask = RefineWithPrior(options.prior, image, subtraction, mask, *prior);
    mask = CleanMask(options.cleanup, mask);
    out.used_prior = true;
  }
  out.mask = mask;
  out.shadow = subtraction.shadow & ~mask;
  return out;
}

}  // namespace vbc
