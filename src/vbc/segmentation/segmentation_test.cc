// The segmentation stage on generated images with known answers: a smooth backdrop with sensor
// noise, an "actor" of known shape, a cast shadow, specks, a camouflaged patch and a passer-by.
#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

#include "vbc/segmentation/background_subtraction.h"
#include "vbc/segmentation/mask_cleanup.h"
#include "vbc/segmentation/prior_refinement.h"
#include "vbc/segmentation/segment_view.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

constexpr int kWidth = 320, kHeight = 240;

// A backdrop: a vertical grey-blue gradient with a little horizontal texture.
cv::Mat Backdrop() {
  cv::Mat plate(kHeight, kWidth, CV_8UC3);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      const double t = static_cast<double>(y) / kHeight;
      const double ripple = 6 * std::sin(x * 0.15);
      plate.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(150 - 40 * t + ripple),
                                            cv::saturate_cast<uint8_t>(140 - 40 * t + ripple),
                                            cv::saturate_cast<uint8_t>(130 - 40 * t));
    }
  }
  return plate;
}

cv::Mat AddNoise(const cv::Mat& image, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sigma);
  cv::Mat out = image.clone();
  for (int y = 0; y < out.rows; ++y)
    for (int x = 0; x < out.cols * 3; ++x) out.ptr<uint8_t>(y)[x] = cv::saturate_cast<uint8_t>(out.ptr<uint8_t>(y)[x] + noise(rng));
  return out;
}

// The "actor": a body (ellipse) with two arms, leaving an enclosed gap between arm and body.
cv::Mat ActorShape() {
  cv::Mat mask = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  cv::ellipse(mask, cv::Point(160, 120), cv::Size(30, 80), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::rectangle(mask, cv::Rect(105, 60, 12, 90), cv::Scalar(255), cv::FILLED);   // left arm
  cv::rectangle(mask, cv::Rect(105, 60, 60, 12), cv::Scalar(255), cv::FILLED);   // shoulder joining it
  cv::rectangle(mask, cv::Rect(105, 140, 40, 10), cv::Scalar(255), cv::FILLED);  // hand to hip: a gap
  return mask;
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  const double united = cv::countNonZero(a | b);
  return united > 0 ? cv::countNonZero(a & b) / united : 1.0;
}

// A frame: the backdrop, the actor painted red-ish, a cast shadow on the floor right of it.
struct Scene {
  cv::Mat plate, image, actor, shadow;
};
Scene MakeScene(unsigned seed) {
  Scene s;
  s.plate = Backdrop();
  s.actor = ActorShape();
  s.shadow = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  cv::ellipse(s.shadow, cv::Point(230, 200), cv::Size(50, 14), 0, 0, 360, cv::Scalar(255), cv::FILLED);
  cv::Mat image = s.plate.clone();
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      cv::Vec3b& p = image.at<cv::Vec3b>(y, x);
      if (s.shadow.at<uint8_t>(y, x)) p = cv::Vec3b(p[0] * 0.6, p[1] * 0.6, p[2] * 0.6);
      if (s.actor.at<uint8_t>(y, x)) p = cv::Vec3b(40 + (x % 7) * 3, 50, 170 + (y % 5) * 4);
    }
  }
  s.image = AddNoise(image, 2.0, seed);
  s.plate = AddNoise(s.plate, 2.0, seed + 1000);
  return s;
}

TEST(BackgroundSubtraction, FindsTheActorSuppressesTheShadowAndEstimatesTheNoise) {
  const Scene s = MakeScene(1);
  const SubtractionResult r = SubtractBackground(SubtractionOptions{}, s.image, s.plate);
  // Image and plate each carry sigma 2: their difference has sigma 2 sqrt(2).
  EXPECT_NEAR(r.noise_sigma, 2.0 * std::sqrt(2.0), 0.4);
  EXPECT_GT(Iou(r.foreground, s.actor), 0.99);
  // The shadow is recognized as such, not as foreground.
  const cv::Mat shadow_only = s.shadow & ~s.actor;
  EXPECT_GT(cv::countNonZero(r.shadow & shadow_only), 0.98 * cv::countNonZero(shadow_only));
  EXPECT_LT(cv::countNonZero(r.foreground & shadow_only), 10);
  // Without shadow suppression the shadow is foreground.
  SubtractionOptions no_shadows;
  no_shadows.suppress_shadows = false;
  const SubtractionResult plain = SubtractBackground(no_shadows, s.image, s.plate);
  EXPECT_GT(cv::countNonZero(plain.foreground & shadow_only), 0.98 * cv::countNonZero(shadow_only));
  // A given noise level is used as given.
  SubtractionOptions given;
  given.noise_sigma = 3.5;
  EXPECT_EQ(SubtractBackground(given, s.image, s.plate).noise_sigma, 3.5);
}

TEST(BackgroundSubtraction, RejectsMismatchedInputsAndBadOptions) {
  const Scene s = MakeScene(2);
  EXPECT_THROW(SubtractBackground(SubtractionOptions{}, s.image, s.plate(cv::Rect(0, 0, 100, 100)).clone()), InputError);
  cv::Mat grey;
  cv::cvtColor(s.image, grey, cv::COLOR_BGR2GRAY);
  EXPECT_THROW(SubtractBackground(SubtractionOptions{}, grey, s.plate), InputError);
  SubtractionOptions bad;
  bad.shadow_min_brightness = 0.99;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(MaskCleanup, RemovesSpecksFillsPinholesAndKeepsTheGapBetweenArmAndBody) {
  cv::Mat mask = ActorShape();
  const cv::Mat truth = mask.clone();
  mask.at<uint8_t>(10, 10) = 255;                                               // speck
  cv::rectangle(mask, cv::Rect(290, 20, 3, 3), cv::Scalar(255), cv::FILLED);  // speck
  mask.at<uint8_t>(120, 160) = 0;                                              // pinhole
  mask.at<uint8_t>(100, 150) = 0;
  const cv::Mat clean = CleanMask(CleanupOptions{}, mask);
  EXPECT_EQ(cv::countNonZero(clean != truth), 0);
  // The enclosed gap between the arm and the body (about 700 px) is not a pinhole.
  const int gap = cv::countNonZero(truth(cv::Rect(117, 72, 20, 68)) == 0);
  EXPECT_GT(gap, 500);
}

TEST(PriorRefinement, RecoversACamouflagedPatchAndDropsAPasserBy) {
  Scene s = MakeScene(3);
  // Camouflage: part of the body has the background's colour exactly.
  const cv::Rect patch(150, 100, 16, 30);
  s.plate(patch).copyTo(s.image(patch));
  // A passer-by far from the actor.
  cv::rectangle(s.image, cv::Rect(260, 40, 30, 90), cv::Scalar(30, 160, 60), cv::FILLED);
  const SegmentationOptions options;
  const ViewSegmentation without = SegmentView(options, s.image, s.plate, cv::Mat());
  EXPECT_FALSE(without.used_prior);
  // The prior: the actor's shape, a little off (tracking error of 2 px).
  cv::Mat prior;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 2, 0, 1, -1);
  cv::warpAffine(s.actor, prior, shift, s.actor.size(), cv::INTER_NEAREST);
  const ViewSegmentation with = SegmentView(options, s.image, s.plate, prior);
  EXPECT_TRUE(with.used_prior);
  // Without the prior the patch is a hole and the passer-by is kept.
  EXPECT_GT(cv::countNonZero(without.mask(cv::Rect(260, 40, 30, 90))), 2000);
  EXPECT_LT(cv::countNonZero(without.mask(patch)), 100);
  // With it, both are right.
  EXPECT_EQ(cv::countNonZero(with.mask(cv::Rect(250, 30, 50, 110))), 0);
  EXPECT_GT(cv::countNonZero(with.mask(patch)), 0.9 * patch.area());
  EXPECT_GT(Iou(with.mask, s.actor), 0.98);
  EXPECT_GT(Iou(with.mask, s.actor), Iou(without.mask, s.actor));
  // An empty prior: nothing is the actor.
  EXPECT_EQ(cv::countNonZero(SegmentView(options, s.image, s.plate, cv::Mat::zeros(s.actor.size(), CV_8UC1)).mask), 0);
  EXPECT_THROW(SegmentView(options, s.image, s.plate, cv::Mat::zeros(10, 10, CV_8UC1)), InputError);
}

}  // namespace
}  // namespace vbc
