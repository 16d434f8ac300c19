// Background plates: the median (known answers), frame spreading, and plate folders as users
// keep them (one image per camera, or a folder of plate images per camera), with bad input.
#include "vbc/database/plate_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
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

TEST(MedianPlate, IsThePerPixelMedianAndIgnoresAnActorPassingThrough) {
  const cv::Mat backdrop = Backdrop();
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 5; ++i) {
    cv::Mat f = backdrop.clone();
    // A square that is somewhere else in every frame.
    cv::rectangle(f, cv::Rect(20 + 60 * i, 100, 40, 40), cv::Scalar(0, 255, 0), cv::FILLED);
    frames.push_back(f);
  }
  const cv::Mat plate = MedianPlate(frames);
  EXPECT_EQ(cv::norm(plate, backdrop, cv::NORM_INF), 0.0);
  // Known answer of the lower middle for an even count: {1, 5, 9, 200} -> 5.
  std::vector<cv::Mat> four;
  for (int v : {200, 1, 9, 5}) four.push_back(cv::Mat(2, 2, CV_8UC3, cv::Scalar(v, v, v)));
  EXPECT_EQ(MedianPlate(four).at<cv::Vec3b>(1, 1), cv::Vec3b(5, 5, 5));
  four.push_back(cv::Mat(3, 2, CV_8UC3));
  EXPECT_THROW(MedianPlate(four), InputError);
  EXPECT_THROW(MedianPlate({}), InputError);
}

TEST(MedianPlateExcluding, RecoversTheBackgroundBehindAnActorWhoStaysInPlace) {
  const cv::Mat backdrop = Backdrop();
  // An actor who covers one place in 4 of 5 frames: the plain median keeps him.
  std::vector<cv::Mat> frames, excluded;
  const cv::Rect body(100, 80, 60, 100);
  for (int i = 0; i < 5; ++i) {
    cv::Mat f = backdrop.clone(), e(kHeight, kWidth, CV_8UC1, cv::Scalar(0));
    const cv::Rect at = body + cv::Point(i == 4 ? 120 : 3 * i, 0);  // sways, then steps aside
    cv::rectangle(f, at, cv::Scalar(0, 200, 255), cv::FILLED);
    cv::rectangle(e, cv::Rect(at.x - 5, at.y - 5, at.width + 10, at.height + 10), cv::Scalar(255), cv::FILLED);
    frames.push_back(f);
    excluded.push_back(e);
  }
  EXPECT_GT(cv::norm(MedianPlate(frames)(body), backdrop(body), cv::NORM_INF), 100.0);
  cv::Mat fallback;
  const cv::Mat plate = MedianPlateExcluding(frames, excluded, 1, &fallback);
  EXPECT_EQ(cv::norm(plate, backdrop, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::countNonZero(fallback), 0);
  // Asking for two free frames where only one is: the plain median there, and marked.
  const cv::Mat strict = MedianPlateExcluding(frames, excluded, 2, &fallback);
  EXPECT_GT(cv::countNonZero(fallback), 0);
  EXPECT_EQ(cv::norm(strict, MedianPlate(frames), cv::NORM_INF, fallback), 0.0);
  // Bad input: a mask count or size that is not the frames'.
  EXPECT_THROW(MedianPlateExcluding(frames, {excluded[0]}, 1), InputError);
  excluded[2] = cv::Mat(3, 3, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(MedianPlateExcluding(frames, excluded, 1), InputError);
}

TEST(SpreadFrames, AreDistinctAscendingAndSpanTheRange) {
  EXPECT_EQ(SpreadFrames(10, 3), (std::vector<int>{0, 4, 9}));
  EXPECT_EQ(SpreadFrames(3, 31), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(SpreadFrames(7, 1), (std::vector<int>{3}));
  EXPECT_TRUE(SpreadFrames(0, 5).empty());
  const std::vector<int> many = SpreadFrames(1000, 31);
  EXPECT_EQ(many.size(), 31u);
  EXPECT_EQ(many.front(), 0);
  EXPECT_EQ(many.back(), 999);
  EXPECT_TRUE(std::is_sorted(many.begin(), many.end()));
}

TEST(PlateFolder, ReadsOneImagePerCameraOrTheMedianOfAFolderAndNamesBadFiles) {
  const fs::path dir = testing::TempDir("plate_folder");
  fs::remove_all(dir);
  fs::create_directories(dir / "b");
  const cv::Mat backdrop = Backdrop();
  std::vector<Camera> cameras(2);
  cameras[0].name = "a";
  cameras[1].name = "b";
  for (Camera& c : cameras) {
    c.width = kWidth;
    c.height = kHeight;
  }
  cv::imwrite((dir / "a.png").string(), backdrop);
  // Camera b: three plates, one with somebody walking through.
  for (int i = 0; i < 3; ++i) {
    cv::Mat plate = backdrop.clone();
    if (i == 1) cv::rectangle(plate, cv::Rect(100, 50, 40, 120), cv::Scalar(0, 0, 255), cv::FILLED);
    cv::imwrite((dir / "b" / ("plate" + std::to_string(i) + ".png")).string(), plate);
  }
  const std::vector<cv::Mat> plates = ReadPlateFolder(dir, cameras);
  ASSERT_EQ(plates.size(), 2u);
  EXPECT_EQ(cv::norm(plates[0], backdrop, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(plates[1], backdrop, cv::NORM_INF), 0.0);
  // A plate of the wrong size names its file and both sizes.
  cv::imwrite((dir / "a.png").string(), cv::Mat(10, 20, CV_8UC3, cv::Scalar::all(7)));
  try {
    ReadPlateFolder(dir, cameras);
    FAIL() << "accepted a 20x10 plate";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("a.png"), std::string::npos) << message;
    EXPECT_NE(message.find("20x10"), std::string::npos) << message;
    EXPECT_NE(message.find("320x240"), std::string::npos) << message;
  }
  // A camera without a plate, and a folder that does not exist.
  fs::remove(dir / "a.png");
  EXPECT_THROW(ReadPlateFolder(dir, cameras), InputError);
  EXPECT_THROW(ReadPlateFolder(dir / "nope", cameras), InputError);
}

}  // namespace
}  // namespace vbc
