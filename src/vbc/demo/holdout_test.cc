// `vbc eval holdout` on a small tracked studio capture: the held-out camera's pixels never reach
// the source database, the truth is that camera's images, the three modes are scored; and bad
// input (an unknown camera, a camera that is the only one seeing the actor).
#include "vbc/demo/holdout.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

class HoldoutTest : public testing::SampleActorTest {
 protected:
  static void SetUpTestSuite() {
    SampleActorTest::SetUpTestSuite();
    if (actor_ == nullptr) return;
    db_ = new fs::path(testing::CaptureSmallDatabase(*actor_, "holdout", {"builtin:punch", "builtin:walk"}, /*untracked=*/false));
  }
  static void TearDownTestSuite() { delete db_; }
  static HoldoutOptions Options(const std::string& name) {
    HoldoutOptions o;
    o.database = *db_;
    o.camera = "c2";
    o.output = testing::TempDir(name);
    fs::remove_all(o.output);
    o.quiet = true;
    return o;
  }
  static fs::path* db_;
};
fs::path* HoldoutTest::db_ = nullptr;

TEST_F(HoldoutTest, SynthesizesTheHeldOutCameraFromTheOthersAndScoresTheThreeModes) {
  const HoldoutOptions o = Options("holdout_run");
  const Json summary = RunHoldout(o);
  EXPECT_EQ(summary.at("camera"), "c2");
  EXPECT_EQ(summary.at("sequence"), "punch_dir000");
  EXPECT_EQ(summary.at("frames"), "0:3");
  // The source database has every camera but c2, and the same frames.
  const Database source = Database::Open(o.output / "source_db");
  EXPECT_EQ(source.NumCameras(), 5);
  for (const Camera& c : source.Cameras()) EXPECT_NE(c.name, "c2");
  EXPECT_EQ(source.TotalFrameCount(), 6);
  EXPECT_TRUE(source.tracked());
  // The truth is c2's images and masks.
  const Database db = Database::Open(*db_);
  const int c2 = 2;
  const cv::Mat truth = cv::imread((o.output / "truth" / "frame_000001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(truth.type(), CV_8UC4);
  cv::Mat bgr, alpha;
  cv::cvtColor(truth, bgr, cv::COLOR_BGRA2BGR);
  cv::extractChannel(truth, alpha, 3);
  EXPECT_EQ(cv::norm(bgr, db.ReadImage(db.Sequences()[0].id, 1, c2), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(alpha, db.ReadMask(db.Sequences()[0].id, 1, c2), cv::NORM_INF), 0.0);
  // Every mode synthesized the three frames, in the right place (alpha over c2's mask).
  for (const char* mode : {"full", "static", "best-frame"}) {
    const Json& m = summary.at("metrics").at(mode);
    EXPECT_GT(m.at("psnr").get<double>(), 15) << mode;
    EXPECT_GT(m.at("alpha_iou").get<double>(), 0.6) << mode;
    EXPECT_TRUE(fs::exists(o.output / mode / "frame_000002.png")) << mode;
  }
  EXPECT_TRUE(fs::exists(o.output / "report.html"));
  EXPECT_TRUE(fs::exists(o.output / "eval" / "summary.json"));
}

TEST_F(HoldoutTest, HeldOutFramesLeaveTheDatabaseForEveryCamera) {
  HoldoutOptions o = Options("holdout_frames");
  o.holdout_frames = "1:3";
  const Json summary = RunHoldout(o);
  EXPECT_EQ(summary.at("frames"), "1:3");
  const Database source = Database::Open(o.output / "source_db");
  // punch_dir000 keeps frame 0 only; walk_dir000 is whole.
  ASSERT_EQ(source.Sequences().size(), 2u);
  EXPECT_EQ(source.Sequences()[0].name, "punch_dir000");
  EXPECT_EQ(source.Sequences()[0].num_frames, 1);
  EXPECT_EQ(source.Sequences()[1].num_frames, 3);
}

TEST_F(HoldoutTest, RejectsAnUnknownCameraAndACameraThatAloneSeesTheActor) {
  HoldoutOptions o = Options("holdout_bad");
  o.camera = "c9";
  try {
    RunHoldout(o);
    FAIL() << "an unknown camera was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c9"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("c0"), std::string::npos) << e.what();  // lists the cameras
  }
  // A copy of the database where only c2's masks show the actor.
  const fs::path lonely = testing::CaptureSmallDatabase(*actor_, "holdout_lonely", {"builtin:punch"}, /*untracked=*/false);
  for (int c = 0; c < 6; ++c)
    if (c != 2) testing::OverwriteMasks(lonely, c, 0);
  HoldoutOptions alone = Options("holdout_lonely_out");
  alone.database = lonely;
  try {
    RunHoldout(alone);
    FAIL() << "a camera that alone sees the actor was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("only camera"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vbc
