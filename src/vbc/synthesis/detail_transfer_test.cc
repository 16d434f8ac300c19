// KeepDetail (detail_transfer.h): the average's local mean with the sharp source's detail, only
// inside the region.
#include "vbc/synthesis/detail_transfer.h"

#include <gtest/gtest.h>

#include <random>

#include <opencv2/imgproc.hpp>

namespace vbc::synthesis {
namespace {

// A textured image: random 8-bit noise around mid grey, blurred slightly so it is image-like.
cv::Mat Texture(int seed) {
  cv::Mat t(64, 80, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, 60, 190);
  cv::GaussianBlur(t, t, cv::Size(), 0.7);
  return t;
}

double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b, const cv::Rect& r) {
  cv::Mat d;
  cv::absdiff(a(r), b(r), d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

TEST(KeepDetail, KeepsTheSharpDetailAndTheAveragesMean) {
  const cv::Mat sharp = Texture(1);
  // The average: the sharp image blurred (its detail gone) and 20 levels brighter (a colour
  // correction the averaging found).
  cv::Mat average;
  cv::GaussianBlur(sharp, average, cv::Size(), 3);
  average += cv::Scalar(20, 20, 20);
  const cv::Mat region = cv::Mat::zeros(sharp.size(), CV_8UC1);
  region(cv::Rect(10, 8, 60, 48)).setTo(255);
  cv::Mat result = average.clone();
  KeepDetail(sharp, region, cv::Rect(10, 8, 60, 48), 2.0, &result);
  // Inside (away from the region's edge): the sharp image plus the brightening, within a few
  // levels; far from the blurred average.
  const cv::Rect inner(20, 18, 40, 28);
  cv::Mat expected = sharp + cv::Scalar(20, 20, 20);
  EXPECT_LT(MeanAbsDifference(result, expected, inner), 3.0);
  EXPECT_GT(MeanAbsDifference(average, expected, inner), 8.0);
  // Outside the region nothing changes.
  cv::Mat outside;
  cv::bitwise_not(region, outside);
  cv::Mat changed;
  cv::absdiff(result, average, changed);
  cv::Mat grey;
  cv::cvtColor(changed, grey, cv::COLOR_BGR2GRAY);
  grey.setTo(0, region);
  EXPECT_EQ(cv::countNonZero(grey), 0);
}

TEST(KeepDetail, IsTheIdentityWhenOffOrWhenBothAgree) {
  const cv::Mat sharp = Texture(2);
  cv::Mat average;
  cv::GaussianBlur(sharp, average, cv::Size(), 2);
  const cv::Mat region(sharp.size(), CV_8UC1, cv::Scalar(255));
  const cv::Rect all(0, 0, sharp.cols, sharp.rows);
  cv::Mat off = average.clone();
  KeepDetail(sharp, region, all, 0.0, &off);
  EXPECT_EQ(cv::norm(off, average, cv::NORM_INF), 0);
  cv::Mat same = sharp.clone();
  KeepDetail(sharp, region, all, 2.0, &same);
  EXPECT_EQ(cv::norm(same, sharp, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace vbc::synthesis
