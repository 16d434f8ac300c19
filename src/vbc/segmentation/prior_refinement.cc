#include "vbc/segmentation/prior_refinement.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"

namespace vbc {

void PriorRefinementOptions::Check() const {
  auto bad = [](const char* field, double value, const char* rule) {
    throw InputError("", fmt::format("PriorRefinementOptions::{}", field), fmt::format("{} must be {}", value, rule));
  };
  if (!(outer_band > 0 && outer_band < 1)) bad("outer_band", outer_band, "in (0, 1)");
  if (!(inner_band >= 0 && inner_band < 1)) bad("inner_band", inner_band, "in [0, 1)");
  if (!(certain_sigmas > 0)) bad("certain_sigmas", certain_sigmas, "> 0");
  if (!(certain_min_levels >= 0)) bad("certain_min_levels", certain_min_levels, ">= 0");
  if (iterations < 1) bad("iterations", iterations, ">= 1");
  if (max_grabcut_pixels < 1000) bad("max_grabcut_pixels", max_grabcut_pixels, ">= 1000");
}

namespace {

cv::Mat Disc(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

// GrabCut's colour models start from k-means++, which draws from OpenCV's thread-local RNG: seeded
// the same for every view, a view's mask does not depend on which views its thread did before
// (nor on how a run is split into processes).
constexpr uint64_t kGrabCutSeed = 0x9e3779b97f4a7c15ull;
void GrabCutSeeded(const cv::Mat& image, cv::Mat& labels, int iterations) {
  cv::RNG& rng = cv::theRNG();
  const cv::RNG saved = rng;
  rng = cv::RNG(kGrabCutSeed);
  cv::Mat bgd_model, fgd_model;
  cv::grabCut(image, labels, cv::Rect(), bgd_model, fgd_model, iterations, cv::GC_INIT_WITH_MASK);
  rng = saved;
}

}  // namespace

ShapePrior MeshShapePrior(const PriorRefinementOptions& options, const cv::Mat& projection) {
  options.Check();
  VBC_CHECK(projection.type() == CV_8UC1);
  ShapePrior prior;
  const cv::Rect box = cv::boundingRect(projection);
  if (box.area() == 0) {
    prior.sure = prior.possible = cv::Mat::zeros(projection.size(), CV_8UC1);
    return prior;
  }
  // Bands in pixels, from the projection's height.
  const int outer_px = std::max(2, static_cast<int>(std::lround(options.outer_band * box.height)));
  const int inner_px = static_cast<int>(std::lround(options.inner_band * box.height));
  cv::dilate(projection, prior.possible, Disc(outer_px));
  if (inner_px > 0) {
    cv::erode(projection, prior.sure, Disc(inner_px));
  } else {
    prior.sure = projection.clone();
  }
  prior.likely = projection;
  return prior;
}

cv::Mat RefineWithPrior(const PriorRefinementOptions& options, const cv::Mat& image,
                        const SubtractionResult& subtraction, const cv::Mat& foreground,
                        const ShapePrior& prior) {
  options.Check();
  VBC_CHECK(image.type() == CV_8UC3 && foreground.type() == CV_8UC1);
  VBC_CHECK(prior.sure.type() == CV_8UC1 && prior.possible.type() == CV_8UC1);
  VBC_CHECK(image.size() == foreground.size() && image.size() == prior.sure.size() && image.size() == prior.possible.size());
  VBC_CHECK(prior.unknown_plate.empty() || (prior.unknown_plate.type() == CV_8UC1 && prior.unknown_plate.size() == image.size()));
  VBC_CHECK(subtraction.shadow.size() == image.size() && subtraction.distance.size() == image.size());
  cv::Mat refined = cv::Mat::zeros(image.size(), CV_8UC1);
  const cv::Rect box = cv::boundingRect(prior.possible);
  if (box.area() == 0) return refined;
  const cv::Rect roi = cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4) & cv::Rect(0, 0, image.cols, image.rows);
  const cv::Mat moved_roi = foreground(roi), shadow_roi = subtraction.shadow(roi);
  const cv::Mat distance_roi = subtraction.distance(roi);
  const cv::Mat near = prior.possible(roi), deep = prior.sure(roi);
  const cv::Mat unknown = prior.unknown_plate.empty() ? cv::Mat::zeros(roi.size(), CV_8UC1) : prior.unknown_plate(roi);
  VBC_CHECK(prior.likely.empty() || (prior.likely.type() == CV_8UC1 && prior.likely.size() == image.size()));
  const cv::Mat likely = prior.likely.empty() ? cv::Mat() : prior.likely(roi);

  // "Certain" in noise sigmas, at least certain_min_levels.
  const double certain_sigmas =
      std::max(options.certain_sigmas, subtraction.noise_sigma > 0 ? options.certain_min_levels / subtraction.noise_sigma : 0.0);
  // The trimap GrabCut starts from.
  cv::Mat labels(roi.size(), CV_8UC1, cv::Scalar(cv::GC_BGD));
  for (int y = 0; y < roi.height; ++y) {
    for (int x = 0; x < roi.width; ++x) {
      if (!near.at<uint8_t>(y, x)) continue;
      const bool moved = moved_roi.at<uint8_t>(y, x) != 0;
      const bool certain = moved && distance_roi.at<float>(y, x) >= certain_sigmas;
      uint8_t& label = labels.at<uint8_t>(y, x);
      if (deep.at<uint8_t>(y, x)) {
        label = cv::GC_FGD;
      } else if (unknown.at<uint8_t>(y, x)) {
        // A guessed plate: probable at most, and the prior's shape where it has one.
        const bool actor = likely.empty() ? moved : likely.at<uint8_t>(y, x) != 0;
        label = actor ? cv::GC_PR_FGD : cv::GC_PR_BGD;
      } else if (moved) {
        label = certain ? cv::GC_FGD : cv::GC_PR_FGD;
      } else {
        label = shadow_roi.at<uint8_t>(y, x) ? cv::GC_PR_BGD : cv::GC_BGD;
      }
    }
  }
  // GrabCut needs both models: without a certain or probable background pixel there is nothing
  // to learn one from (the ROI is the whole image and the prior fills it).
  const bool has_fg = cv::countNonZero((labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD)) > 0;
  const bool has_bg = cv::countNonZero((labels == cv::GC_BGD) | (labels == cv::GC_PR_BGD)) > 0;
  if (has_fg && has_bg) {
    const double scale = std::sqrt(static_cast<double>(options.max_grabcut_pixels) / roi.area());
    if (scale >= 1) {
      GrabCutSeeded(image(roi), labels, options.iterations);
    } else {
      // GrabCut on a smaller copy; its answer, brought back up, decides the probable pixels, and
      // the certain ones keep their full-resolution labels.
      const cv::Size small(std::max(1, static_cast<int>(roi.width * scale)), std::max(1, static_cast<int>(roi.height * scale)));
      cv::Mat small_image, small_labels;
      cv::resize(image(roi), small_image, small, 0, 0, cv::INTER_AREA);
      cv::resize(labels, small_labels, small, 0, 0, cv::INTER_NEAREST);
      GrabCutSeeded(small_image, small_labels, options.iterations);
      cv::Mat small_actor = (small_labels == cv::GC_FGD) | (small_labels == cv::GC_PR_FGD), actor;
      cv::resize(small_actor, actor, roi.size(), 0, 0, cv::INTER_LINEAR);
      for (int y = 0; y < roi.height; ++y) {
        for (int x = 0; x < roi.width; ++x) {
          uint8_t& label = labels.at<uint8_t>(y, x);
          if (label == cv::GC_PR_FGD || label == cv::GC_PR_BGD) label = actor.at<uint8_t>(y, x) >= 128 ? cv::GC_PR_FGD : cv::GC_PR_BGD;
        }
      }
    }
  }
  const cv::Mat actor = (labels == cv::GC_FGD) | (labels == cv::GC_PR_FGD);
  actor.copyTo(refined(roi));
  return refined;
}

}  // namespace vbc
