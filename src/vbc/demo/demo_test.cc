#include "vbc/demo/demo.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/demo/compare_video.h"
#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// A folder of `n` flat RGB frames of one colour.
void WriteFlatFrames(const fs::path& folder, int n, cv::Size size, cv::Scalar colour) {
  fs::create_directories(folder);
  for (int t = 0; t < n; ++t) {
    cv::Mat image(size, CV_8UC3, colour);
    cv::imwrite((folder / cv::format("frame_%06d.png", t)).string(), image);
  }
}

TEST(CompareVideoTest, TilesAreTheFramesScaledUnderTheirLabels) {
  CompareVideoOptions o;
  o.tile_scale = 0.5;
  o.label_height = 20;
  const cv::Mat red(40, 60, CV_8UC3, cv::Scalar(0, 0, 255)), blue(40, 60, CV_8UC3, cv::Scalar(255, 0, 0));
  const cv::Mat frame = CompareFrame(o, {"truth", "full"}, {red, blue});
  ASSERT_EQ(frame.cols, 60);
  ASSERT_EQ(frame.rows, 20 + 20);
  // Tile interiors keep their colour; the label bar is dark with light text.
  EXPECT_EQ(frame.at<cv::Vec3b>(30, 10), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(frame.at<cv::Vec3b>(30, 50), cv::Vec3b(255, 0, 0));
  double lo = 0, hi = 0;
  cv::Mat bar;
  cv::cvtColor(frame(cv::Rect(0, 0, 60, 20)), bar, cv::COLOR_BGR2GRAY);
  cv::minMaxLoc(bar, &lo, &hi);
  EXPECT_LE(lo, 40);
  EXPECT_GE(hi, 150);
}

TEST(CompareVideoTest, WritesOneVideoFramePerFrame) {
  const fs::path dir = testing::TempDir("compare_video");
  fs::remove_all(dir);
  WriteFlatFrames(dir / "a", 6, {64, 48}, {0, 0, 200});
  WriteFlatFrames(dir / "b", 6, {64, 48}, {0, 200, 0});
  CompareVideoOptions o;
  o.quiet = true;
  EXPECT_EQ(WriteCompareVideo(o, {{"truth", dir / "a"}, {"full", dir / "b"}}, dir / "compare.mp4"), 6);
  cv::VideoCapture video((dir / "compare.mp4").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_WIDTH)), 64);
  EXPECT_EQ(static_cast<int>(video.get(cv::CAP_PROP_FRAME_HEIGHT)), 28 + 24);
  int frames = 0;
  cv::Mat f;
  while (video.read(f)) ++frames;
  EXPECT_EQ(frames, 6);
  for (const auto& e : fs::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
}

TEST(CompareVideoTest, OneFrameAsAnImage) {
  const fs::path dir = testing::TempDir("compare_image");
  fs::remove_all(dir);
  WriteFlatFrames(dir / "a", 3, {64, 48}, {0, 0, 200});
  WriteFlatFrames(dir / "b", 3, {64, 48}, {0, 200, 0});
  CompareVideoOptions o;
  o.tile_scale = 1;
  WriteCompareImage(o, {{"truth", dir / "a"}, {"full", dir / "b"}}, 2, dir / "strip.png");
  const cv::Mat strip = cv::imread((dir / "strip.png").string());
  ASSERT_EQ(strip.size(), cv::Size(128, 28 + 48));
  EXPECT_EQ(strip.at<cv::Vec3b>(50, 10), cv::Vec3b(0, 0, 200));
  EXPECT_EQ(strip.at<cv::Vec3b>(50, 100), cv::Vec3b(0, 200, 0));
  EXPECT_THROW(WriteCompareImage(o, {{"truth", dir / "a"}}, 3, dir / "x.png"), InputError);
  // A crop shows that region of every frame; one outside the frames is an error.
  o.crop = cv::Rect(8, 4, 20, 30);
  WriteCompareImage(o, {{"truth", dir / "a"}, {"full", dir / "b"}}, 0, dir / "crop.png");
  EXPECT_EQ(cv::imread((dir / "crop.png").string()).size(), cv::Size(40, 28 + 30));
  o.crop = cv::Rect(50, 0, 20, 30);
  EXPECT_THROW(WriteCompareImage(o, {{"truth", dir / "a"}}, 0, dir / "x.png"), InputError);
  EXPECT_FALSE(fs::exists(dir / "x.png"));
}

TEST(CompareVideoTest, BadInputsNameTheProblem) {
  const fs::path dir = testing::TempDir("compare_video_bad");
  fs::remove_all(dir);
  WriteFlatFrames(dir / "a", 4, {64, 48}, {0, 0, 200});
  WriteFlatFrames(dir / "short", 3, {64, 48}, {0, 0, 200});
  WriteFlatFrames(dir / "small", 4, {32, 24}, {0, 0, 200});
  CompareVideoOptions o;
  o.quiet = true;
  EXPECT_THROW(WriteCompareVideo(o, {}, dir / "x.mp4"), InputError);
  EXPECT_THROW(WriteCompareVideo(o, {{"", dir / "a"}}, dir / "x.mp4"), InputError);
  for (const char* other : {"short", "small", "missing"}) {
    try {
      WriteCompareVideo(o, {{"truth", dir / "a"}, {"full", dir / other}}, dir / "x.mp4");
      ADD_FAILURE() << other;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(other), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(dir / "x.mp4"));
  o.fps = 0;
  EXPECT_THROW(WriteCompareVideo(o, {{"truth", dir / "a"}}, dir / "x.mp4"), InputError);
}

TEST(DemoTest, MissingInputsAreNamed) {
  DemoOptions o;
  o.output = testing::TempDir("demo_bad");
  o.query_motion = "/nonexistent/motion.bvh";
  try {
    RunDemo(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/motion.bvh"), std::string::npos) << e.what();
  }
  o = DemoOptions();
  o.query_frames = 1;
  EXPECT_THROW(RunDemo(o), InputError);
}

// The whole demo at a tiny size: every promised file exists, the metrics are there, and the
// video has the query's frames.
TEST(DemoTest, TinyDemoWritesEveryOutput) {
  DemoOptions o;
  if (!fs::exists(o.sample_mesh) || !fs::exists(o.query_motion)) GTEST_SKIP() << "assimp-testmodels absent";
  o.output = testing::TempDir("demo_tiny");
  fs::remove_all(o.output);
  o.database_frames = 10;
  o.directions = 1;
  o.query_frames = 8;
  o.quiet = true;
  const Json summary = RunDemo(o);
  for (const char* f : {"sample.glb", "query.json", "plan.json", "plan.png", "video.mp4", "compare.mp4", "report.html",
                        "summary.json", "eval/summary.json", "full/summary.json", "static/summary.json",
                        "best-frame/summary.json", "ground_truth/frame_000007.png"}) {
    EXPECT_TRUE(fs::exists(o.output / f)) << f;
  }
  for (const char* mode : {"full", "static", "best-frame"}) {
    const double psnr = summary.at("metrics").at(mode).at("psnr").get<double>();
    EXPECT_GT(psnr, 10) << mode;
    EXPECT_LT(psnr, 60) << mode;
  }
  EXPECT_EQ(summary.at("plan").at("frames").get<int>(), 8);
  cv::VideoCapture compare((o.output / "compare.mp4").string());
  ASSERT_TRUE(compare.isOpened());
  EXPECT_EQ(static_cast<int>(compare.get(cv::CAP_PROP_FRAME_WIDTH)), 4 * 320);
  EXPECT_EQ(ReadJsonFile(o.output / "summary.json").at("format"), "vbc-demo");
}

}  // namespace
}  // namespace vbc
