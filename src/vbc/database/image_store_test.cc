#include "vbc/database/image_store.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgproc.hpp>
#include <random>

#include "vbc/util/exception.h"
#include "vbc/util/full_disk_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = testing::TempDir(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

cv::Mat RandomImage(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, cv::Scalar::all(0), cv::Scalar::all(256));
  cv::circle(image, {width / 2, height / 2}, 5 + seed % 7, cv::Scalar(10, 200, 30), -1);
  return image;
}

// A frame that carries its index as a pattern robust to H.264: 10 bits as 10 wide black/white
// bars, plus a frame-varying background.
cv::Mat IndexPatternFrame(int index, int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(40 + (index * 7) % 100, 90, 140));
  const int bar = width / 10;
  for (int bit = 0; bit < 10; ++bit) {
    const cv::Scalar color = ((index >> bit) & 1) ? cv::Scalar::all(255) : cv::Scalar::all(0);
    cv::rectangle(image, cv::Rect(bit * bar, height / 4, bar, height / 2), color, cv::FILLED);
  }
  return image;
}

int DecodeIndexPattern(const cv::Mat& image) {
  const int bar = image.cols / 10;
  int index = 0;
  for (int bit = 0; bit < 10; ++bit) {
    const cv::Rect centre(bit * bar + bar / 4, image.rows * 3 / 8, bar / 2, image.rows / 4);
    const double mean = cv::mean(image(centre))[0];
    if (mean > 128) index |= 1 << bit;
  }
  return index;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(ImageStoreTest, PngRoundTripIsLossless) {
  const fs::path root = FreshDir("image_store_png");
  ImageStore store(root, ImageStoreOptions());
  const cv::Mat image = RandomImage(33, 21, 1);
  cv::Mat mask(21, 33, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, {16, 10}, 6, 255, -1);
  const std::string ref = store.WriteImage("walk", "c0", 7, 45, image);
  EXPECT_EQ(ref, "images/walk/c0/000007.png");
  EXPECT_EQ(store.WriteMask("walk", "c0", 7, mask), "masks/walk/c0/000007.png");
  EXPECT_EQ(MaxAbsDiff(store.ReadImage(ref, 7, 33, 21), image), 0.0);
  EXPECT_EQ(MaxAbsDiff(store.ReadMask("masks/walk/c0/000007.png", 33, 21), mask), 0.0);
  // A size other than the camera's is an error naming the file.
  try {
    store.ReadImage(ref, 7, 32, 21);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000007.png"), std::string::npos) << e.what();
  }
}

TEST(ImageStoreTest, JpegHasQualityOption) {
  const fs::path root = FreshDir("image_store_jpeg");
  ImageStoreOptions options;
  options.format = ImageFormat::kJpeg;
  options.jpeg_quality = 98;
  ImageStore store(root, options);
  cv::Mat image(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) image.at<cv::Vec3b>(y, x) = cv::Vec3b(x * 4, y * 4, 128);
  const std::string ref = store.WriteImage("s", "c1", 0, 30, image);
  EXPECT_EQ(ref, "images/s/c1/000000.jpg");
  const cv::Mat back = store.ReadImage(ref, 0, 64, 64);
  EXPECT_GT(cv::PSNR(back, image), 35.0);
  options.jpeg_quality = 0;
  EXPECT_THROW(options.Check(), InputError);
}

TEST(ImageStoreTest, MissingAndUndecodableFilesNameTheFile) {
  const fs::path root = FreshDir("image_store_bad");
  ImageStore store(root, ImageStoreOptions());
  try {
    store.ReadImage("images/s/c0/000001.png", 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("images/s/c0/000001.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
  }
  fs::create_directories(root / "images/s/c0");
  std::ofstream(root / "images/s/c0/000002.png") << "this is not a PNG file";
  try {
    store.ReadImage("images/s/c0/000002.png", 2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000002.png"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("decoded"), std::string::npos) << e.what();
  }
  EXPECT_THROW(store.ReadImage("videos/s/c0.mp4", 0), InputError);
}

TEST(ImageStoreTest, NamesMustBeFolderNames) {
  EXPECT_NO_THROW(CheckStorageName("walk_dir090", "sequence"));
  EXPECT_THROW(CheckStorageName("../x", "sequence"), InputError);
  EXPECT_THROW(CheckStorageName(".hidden", "camera"), InputError);
  EXPECT_THROW(CheckStorageName("", "camera"), InputError);
  EXPECT_THROW(CheckStorageName("a b", "camera"), InputError);
  EXPECT_EQ(ImageFormatFromName("jpeg"), ImageFormat::kJpeg);
  EXPECT_THROW(ImageFormatFromName("tiff"), InputError);
}

TEST(ImageStoreTest, RemovesTemporaryFiles) {
  const fs::path root = FreshDir("image_store_tmp");
  fs::create_directories(root / "images/s/c0");
  std::ofstream(root / "images/s/c0/.000001.tmp123-0.png") << "partial";
  std::ofstream(root / "images/s/c0/000001.png") << "kept";
  ImageStore store(root, ImageStoreOptions());
  EXPECT_EQ(store.RemoveTemporaryFiles(), 1);
  EXPECT_TRUE(fs::exists(root / "images/s/c0/000001.png"));
}

// Frame-accurate random access: frames carry their index as a pattern; random frames decode to
// their own index, in any order, with an odd frame size (padded for H.264 and cropped back).
TEST(ImageStoreTest, Mp4RandomAccessIsFrameAccurate) {
  const fs::path root = FreshDir("image_store_mp4");
  ImageStoreOptions options;
  options.format = ImageFormat::kMp4;
  options.decode_cache_frames = 4;
  const int width = 161, height = 91, num_frames = 120;
  std::string ref;
  {
    ImageStore store(root, options);
    for (int f = 0; f < num_frames; ++f) {
      ref = store.WriteImage("seq", "c0", f, 30, IndexPatternFrame(f, width, height));
    }
    EXPECT_EQ(ref, "videos/seq/c0.mp4");
    EXPECT_FALSE(fs::exists(root / ref));  // not final until the sequence completes
    store.FinishVideos("seq", num_frames);
    EXPECT_TRUE(fs::exists(root / ref));
  }
  ImageStore store(root, options);
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, num_frames - 1);
  std::vector<int> order = {0, num_frames - 1, 1, 2, 3, 50, 49, 51, 10, 119, 60};
  for (int i = 0; i < 40; ++i) order.push_back(pick(rng));
  for (int f : order) {
    const cv::Mat image = store.ReadImage(ref, f, width, height);
    ASSERT_EQ(image.cols, width);
    ASSERT_EQ(image.rows, height);
    EXPECT_EQ(DecodeIndexPattern(image), f) << "requested frame " << f;
    EXPECT_GT(cv::PSNR(image, IndexPatternFrame(f, width, height)), 25.0) << f;
  }
  EXPECT_THROW(store.ReadImage(ref, num_frames), InputError);
}

TEST(ImageStoreTest, Mp4DiscardRemovesPartialVideos) {
  const fs::path root = FreshDir("image_store_mp4_discard");
  ImageStoreOptions options;
  options.format = ImageFormat::kMp4;
  ImageStore store(root, options);
  for (int f = 0; f < 5; ++f) store.WriteImage("seq", "c0", f, 30, IndexPatternFrame(f, 64, 48));
  EXPECT_TRUE(fs::exists(root / "videos/seq/.c0.tmp-partial.mp4"));
  store.DiscardVideos("seq");
  EXPECT_FALSE(fs::exists(root / "videos/seq/.c0.tmp-partial.mp4"));
  EXPECT_FALSE(fs::exists(root / "videos/seq/c0.mp4"));
}

// A full disk was reported as "cannot open an H.264 (avc1) video writer" (issue 26).
TEST(ImageStoreTest, Mp4OnAFullDiskIsNoSpaceLeft) {
  const fs::path dir = testing::TempDir("mp4_full_disk") / "mnt";
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(RandomImage(160, 120, i));
  const std::optional<std::string> message = testing::MessageOnFullDisk(
      dir, [&](const fs::path& folder) { WriteMp4Atomically(folder / "video.mp4", frames, 30); });
  if (!message) GTEST_SKIP() << "cannot mount a tmpfs in a user namespace here";
  EXPECT_EQ(*message, "no space left on device writing " + (dir / "video.mp4").string());
}

}  // namespace
}  // namespace vbc
