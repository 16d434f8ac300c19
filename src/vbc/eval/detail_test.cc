#include "vbc/eval/detail.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "vbc/eval/eval_test_util.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

using testing::ActorMask;
using testing::TexturedImage;

const cv::Size kSize(160, 120);

cv::Mat Blurred(const cv::Mat& image, double sigma) {
  cv::Mat out;
  cv::GaussianBlur(image, out, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT_101);
  return out;
}

// Unsharp masking: image + amount (image - blurred).
cv::Mat Sharpened(const cv::Mat& image, double amount) {
  cv::Mat out;
  cv::addWeighted(image, 1 + amount, Blurred(image, 1.5), -amount, 0, out);
  return out;
}

TEST(DetailTest, IdenticalImagesGiveRatioOne) {
  const DetailOptions options;
  const cv::Mat a = TexturedImage(1, kSize);
  const cv::Mat region = DetailRegion(options, ActorMask(kSize));
  EXPECT_EQ(DetailRatio(options, a, a, region), 1.0);
}

TEST(DetailTest, BlurLowersTheRatioMonotonically) {
  const DetailOptions options;
  const cv::Mat truth = TexturedImage(2, kSize);
  const cv::Mat region = DetailRegion(options, ActorMask(kSize));
  double previous = 1;
  for (double sigma : {0.5, 1.0, 2.0, 3.0}) {
    const double ratio = DetailRatio(options, Blurred(truth, sigma), truth, region);
    EXPECT_LT(ratio, previous) << "sigma " << sigma;
    EXPECT_GT(ratio, 0);
    previous = ratio;
  }
}

TEST(DetailTest, SharpeningRaisesTheRatioAboveOne) {
  const DetailOptions options;
  const cv::Mat truth = TexturedImage(3, kSize, 60, 195);  // room to sharpen without clipping
  const cv::Mat region = DetailRegion(options, ActorMask(kSize));
  const double mild = DetailRatio(options, Sharpened(truth, 0.5), truth, region);
  EXPECT_GT(mild, 1.05);
  EXPECT_GT(DetailRatio(options, Sharpened(truth, 1.5), truth, region), mild);
}

TEST(DetailTest, BoxAroundTheRegionEqualsTheWholeImage) {
  // Blur and Laplacian of the whole image in double, averaged over the region.
  const DetailOptions options;
  const cv::Mat image = TexturedImage(4, kSize);
  cv::Mat corner(kSize, CV_8UC1, cv::Scalar(0));
  cv::rectangle(corner, cv::Rect(kSize.width - 40, 0, 40, 30), cv::Scalar(255), cv::FILLED);
  cv::Mat grey;
  image.convertTo(grey, CV_64FC3);
  cv::transform(grey, grey, cv::Matx13d(0.114, 0.587, 0.299));
  cv::GaussianBlur(grey, grey, cv::Size(7, 7), 1.0, 1.0, cv::BORDER_REFLECT_101);
  cv::Mat laplacian;
  cv::Laplacian(grey, laplacian, CV_64F, 1, 1, 0, cv::BORDER_REFLECT_101);
  for (const cv::Mat& region : {ActorMask(kSize), corner}) {
    const double expected = cv::mean(cv::abs(laplacian), region)[0];
    EXPECT_NEAR(MeanDetail(options, image, region), expected, 1e-4 * expected);
  }
}

TEST(DetailTest, RegionIsTheMaskErodedByTheRadius) {
  DetailOptions options;
  cv::Mat mask(60, 80, CV_8UC1, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(20, 10, 30, 40), cv::Scalar(255), cv::FILLED);
  EXPECT_EQ(cv::boundingRect(DetailRegion(options, mask)), cv::Rect(22, 12, 26, 36));
  options.erosion_px = 0;
  EXPECT_EQ(cv::countNonZero(DetailRegion(options, mask)), 30 * 40);
}

TEST(DetailTest, UndefinedWithoutTruthDetailOrRegion) {
  const DetailOptions options;
  const cv::Mat flat(kSize, CV_8UC3, cv::Scalar::all(100)), textured = TexturedImage(5, kSize);
  EXPECT_TRUE(std::isnan(DetailRatio(options, textured, flat, DetailRegion(options, ActorMask(kSize)))));
  EXPECT_TRUE(std::isnan(DetailRatio(options, textured, textured, cv::Mat::zeros(kSize, CV_8UC1))));
}

TEST(DetailTest, BadOptionsAreRejected) {
  DetailOptions options;
  options.blur_sigma_px = 0;
  EXPECT_THROW(options.Check(), InputError);
  options = DetailOptions();
  options.erosion_px = -1;
  EXPECT_THROW(options.Check(), InputError);
}

}  // namespace
}  // namespace vbc
