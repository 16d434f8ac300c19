#include "vbc/eval/flip.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "vbc/eval/eval_test_util.h"
#include "vbc/eval/flip_model.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

using testing::ActorMask;
using testing::TexturedImage;

cv::Mat Blurred(const cv::Mat& image, double sigma) {
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
  return out;
}

double MaxOf(const cv::Mat& map) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(map, &lo, &hi);
  return hi;
}

TEST(FlipTest, IdenticalImagesGiveZero) {
  const FlipOptions options;
  const cv::Mat a = TexturedImage(1, cv::Size(120, 90));
  EXPECT_EQ(MaxOf(ComputeFlipMap(options, a, a)), 0.0);
  EXPECT_EQ(ComputeFlip(options, a, a, ActorMask(a.size())), 0.0);
}

TEST(FlipTest, BlackAgainstWhiteIsNearOne) {
  // Uniform images (no features): the colour term alone, HyAB = ΔL* = 100, compressed by qc and
  // mapped above pt since 100^0.7 > pc·cmax.
  const FlipOptions options;
  const cv::Mat black(40, 50, CV_8UC3, cv::Scalar::all(0)), white(40, 50, CV_8UC3, cv::Scalar::all(255));
  const cv::Mat map = ComputeFlipMap(options, black, white);
  EXPECT_GT(cv::mean(map)[0], 0.95);
  EXPECT_LE(MaxOf(map), 1.0);
  // Pure green against pure blue is the largest colour difference: 1.
  const cv::Mat green(40, 50, CV_8UC3, cv::Scalar(0, 255, 0)), blue(40, 50, CV_8UC3, cv::Scalar(255, 0, 0));
  EXPECT_NEAR(cv::mean(ComputeFlipMap(options, green, blue))[0], 1.0, 1e-5);
}

TEST(FlipTest, SmallColourShiftGivesSmallError) {
  const FlipOptions options;
  const cv::Mat a = TexturedImage(2, cv::Size(120, 90));
  const cv::Mat shifted = a + cv::Scalar(0, 0, 3);  // 3 levels more red
  const double e = ComputeFlip(options, shifted, a, ActorMask(a.size()));
  EXPECT_GT(e, 0.0);
  EXPECT_LT(e, 0.1);
  // A bigger shift is a bigger error.
  EXPECT_LT(e, ComputeFlip(options, a + cv::Scalar(0, 0, 20), a, ActorMask(a.size())));
}

TEST(FlipTest, BlurRaisesTheErrorMonotonically) {
  const FlipOptions options;
  const cv::Mat truth = TexturedImage(3, cv::Size(160, 120));
  const cv::Mat region = ActorMask(truth.size());
  double previous = 0;
  for (double sigma : {0.5, 1.0, 2.0, 3.0, 5.0}) {
    const double e = ComputeFlip(options, Blurred(truth, sigma), truth, region);
    EXPECT_GT(e, previous) << "sigma " << sigma;
    EXPECT_LE(e, 1.0);
    previous = e;
  }
}

TEST(FlipTest, AgreesWithTheDirectReference) {
  FlipOptions options;
  const cv::Mat truth = TexturedImage(4, cv::Size(64, 48));
  cv::Mat test = Blurred(truth, 1.2) + cv::Scalar(4, -3, 2);
  for (double ppd : {67.0, 30.0}) {
    options.pixels_per_degree = ppd;
    const cv::Mat fast = ComputeFlipMap(options, test, truth);
    const cv::Mat reference = ComputeFlipMapReference(options, test, truth);
    cv::Mat diff;
    cv::absdiff(fast, reference, diff);
    EXPECT_LT(MaxOf(diff), 1e-3) << "ppd " << ppd;
    EXPECT_LT(cv::mean(diff)[0], 1e-5) << "ppd " << ppd;
    EXPECT_GT(cv::mean(reference)[0], 0.01);
  }
}

TEST(FlipTest, RegionMeanOnTheGrownBoxEqualsTheWholeMap) {
  const FlipOptions options;
  const cv::Mat truth = TexturedImage(5, cv::Size(200, 150));
  const cv::Mat test = Blurred(truth, 1.5);
  const cv::Mat whole = ComputeFlipMap(options, test, truth);
  // An actor in the middle, and one touching the image's corner.
  cv::Mat corner(truth.size(), CV_8UC1, cv::Scalar(0));
  cv::circle(corner, cv::Point(5, 5), 30, cv::Scalar(255), cv::FILLED);
  for (const cv::Mat& region : {ActorMask(truth.size()), corner}) {
    EXPECT_NEAR(ComputeFlip(options, test, truth, region), cv::mean(whole, region)[0], 1e-6);
  }
}

TEST(FlipTest, FeatureKernelsAreNormalizedAsThePaperSays) {
  const flip::FeatureKernels k = flip::MakeFeatureKernels(FlipOptions());
  double g = 0, first_pos = 0, first_neg = 0, second_pos = 0, second_neg = 0;
  for (size_t i = 0; i < k.gaussian.size(); ++i) {
    g += k.gaussian[i];
    (k.first[i] > 0 ? first_pos : first_neg) += k.first[i];
    (k.second[i] > 0 ? second_pos : second_neg) += k.second[i];
  }
  EXPECT_NEAR(g, 1, 1e-12);
  EXPECT_NEAR(first_pos, 1, 1e-12);
  EXPECT_NEAR(first_neg, -1, 1e-12);
  EXPECT_NEAR(second_pos, 1, 1e-12);
  EXPECT_NEAR(second_neg, -1, 1e-12);
  // At 67 ppd: σ = 0.041 · 67 = 2.75 px, reach 9 px; the CSF reach ceil(3 · 0.045 · 67) = 10 px.
  EXPECT_EQ(k.gaussian.size(), 19u);
  EXPECT_EQ(flip::CsfRadius(FlipOptions()), 10);
}

TEST(FlipTest, FloatCubeRootIsAccurate) {
  for (float t = 0.008f; t < 1.2f; t *= 1.01f)
    EXPECT_NEAR(flip::CubeRoot(t), std::cbrt(static_cast<double>(t)), 3e-7 * std::cbrt(t)) << t;
}

TEST(FlipTest, ColourSpacesRoundTrip) {
  for (const std::array<double, 3>& rgb : {std::array<double, 3>{0.2, 0.5, 0.9}, {1, 1, 1}, {0, 0, 0}}) {
    const std::array<double, 3> back = flip::YcxczToLinearRgb(flip::LinearRgbToYcxcz(rgb));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(back[k], rgb[k], 1e-9);
  }
  // The white is (100, 0, 0) in YCxCz and in (Hunt-adjusted) L*a*b*.
  const std::array<double, 3> white = flip::LinearRgbToYcxcz(flip::Colour<double>{1, 1, 1});
  EXPECT_NEAR(white[0], 100, 1e-9);
  EXPECT_NEAR(white[1], 0, 1e-9);
  EXPECT_NEAR(white[2], 0, 1e-9);
  const std::array<double, 3> lab = flip::LinearRgbToHuntLab(flip::Colour<double>{1, 1, 1});
  EXPECT_NEAR(lab[0], 100, 1e-9);
  EXPECT_NEAR(lab[1], 0, 1e-9);
}

TEST(FlipTest, BadOptionsAreRejected) {
  FlipOptions options;
  options.pixels_per_degree = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = FlipOptions();
  options.pc = 1;
  EXPECT_THROW(options.Check(), InputError);
  EXPECT_NO_THROW(FlipOptions().Check());
}

}  // namespace
}  // namespace vbc
