// SynthTest (synth_test_util.h): plans, images, cameras and backgrounds that are wrong or empty.
#include "vbc/synthesis/synth_test_util.h"

namespace vbc::synth_test {
namespace {

TEST_F(SynthTest, PlanOfAnotherDatabaseIsAnInputError) {
  Json plan = Plan();
  plan["frames"][0]["match"]["db_sequence_id"] = 999;
  SynthCommandOptions o = SynthCommand("other_db", "0:1", 1);
  o.plan = WritePlan(plan, "plan_other_db.json");
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("999"), std::string::npos) << message;
  EXPECT_NE(message.find("another database"), std::string::npos) << message;
}

// A partner_weight of 1e308 changed pixels, and get<int>() wrapped a frame of 2^32 to 0 (issue 26).
TEST_F(SynthTest, PlanNumbersOutsideTheirRangeAreInputErrors) {
  Json plan = Plan();
  plan["frames"][0]["transition"] = {{"index", 0}, {"partner", plan["frames"][0]["match"]}, {"partner_weight", 1e308}};
  SynthCommandOptions o = SynthCommand("bad_weight", "0:1", 1);
  o.plan = WritePlan(plan, "plan_bad_weight.json");
  std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("plan_bad_weight.json: field 'frames[0].transition.partner_weight': 1e+308 is outside the "
                         "allowed range [0, 1]"),
            std::string::npos)
      << message;
  plan = Plan();
  plan["frames"][0]["match"]["frame"] = 4294967296u;
  o = SynthCommand("bad_frame", "0:1", 1);
  o.plan = WritePlan(plan, "plan_bad_frame.json");
  message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("field 'frames[0].match.frame': 4294967296 is outside the allowed range"), std::string::npos)
      << message;
}

// A "how" of another type and a transition without its partner escaped as JSON type_error and
// out_of_range: "internal error" (issue 26).
TEST_F(SynthTest, PlanFieldsOfAnotherShapeAreInputErrors) {
  Json plan = Plan();
  plan["frames"][0]["how"] = Json::array({1, 2});
  SynthCommandOptions o = SynthCommand("bad_shape", "0:1", 1);
  o.plan = WritePlan(plan, "plan_bad_shape.json");
  std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("plan_bad_shape.json"), std::string::npos) << message;
  EXPECT_NE(message.find("frames[0]: \"how\""), std::string::npos) << message;
  plan = Plan();
  plan["frames"][1]["transition"] = {{"index", 0}};
  o.plan = WritePlan(plan, "plan_bad_shape.json");
  message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("plan_bad_shape.json"), std::string::npos) << message;
  EXPECT_NE(message.find("frames[1].transition"), std::string::npos) << message;
}

TEST_F(SynthTest, PlanWithSwappedCameraNamesIsAnInputError) {
  Json plan = Plan();
  Json& match = plan["frames"][0]["match"];
  const int c = match["camera_index"].get<int>();
  const std::string wrong = fmt::format("cam{:02d}", (c + 1) % 5);
  match["camera"] = wrong;
  SynthCommandOptions o = SynthCommand("swapped", "0:1", 1);
  o.plan = WritePlan(plan, "plan_swapped.json");
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("'" + wrong + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("frames[0].match"), std::string::npos) << message;
}

TEST_F(SynthTest, MissingSourceImageIsAnInputErrorNamingTheFile) {
  const fs::path db = *dir_ / "db_missing";
  CopyFolder(*dir_ / "db", db);
  const Json plan = Plan();
  const fs::path missing = ImageFile(db, plan["frames"][0]["match"]);
  ASSERT_TRUE(fs::exists(missing)) << missing;
  fs::remove(missing);
  SynthCommandOptions o = SynthCommand("missing", "0:1", 1);
  o.database = db;
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(missing.string()), std::string::npos) << message;
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
}

TEST_F(SynthTest, CameraThatSeesNothingGivesBackgroundOnlyFrames) {
  Query away = ReadQuery(*dir_ / "query.json");
  FixedPathOptions fixed;
  fixed.position_in_world = Vec3d(0, 1.5, 4);
  fixed.target_in_world = Vec3d(0, 1.5, 10);  // looking away from the studio centre
  away.camera_path = CameraPath::Fixed(fixed);
  WriteQuery(*dir_ / "query_away.json", away);
  Json plan = Plan();
  plan["query"] = (*dir_ / "query_away.json").string();
  SynthCommandOptions o = SynthCommand("away", "0:3", 2);
  o.plan = WritePlan(plan, "plan_away.json");
  o.background = "#204060";
  const Json summary = RunSynth(o);
  EXPECT_EQ(summary["empty_frames"], 3);
  EXPECT_EQ(summary["holes"]["silhouette_pixels"], 0);
  for (int t = 0; t < 3; ++t) {
    const cv::Mat rgba = ReadRgba(*dir_ / "away" / FrameName(t));
    ASSERT_EQ(rgba.size(), cv::Size(kWidth, kHeight));
    // Everything is the background colour (BGR 0x60, 0x40, 0x20), alpha 0.
    std::vector<cv::Mat> ch;
    cv::split(rgba, ch);
    EXPECT_EQ(cv::countNonZero(ch[3]), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[0] != 0x60), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[1] != 0x40), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[2] != 0x20), 0) << t;
  }
}

TEST_F(SynthTest, MissingBackgroundPlateIsAnInputErrorBeforeAnyFrame) {
  const fs::path plates = *dir_ / "plates_without_32";
  CopyFolder(*dir_ / "gt" / "backdrop", plates);
  fs::remove(plates / FrameName(32));
  // Frames 0-19 in full mode with a 15-frame window average frames up to 34: plate 32 is needed.
  SynthCommandOptions o = SynthCommand("missing_plate", "0:20", 2);
  o.synth.temporal_filter.radius = 15;
  o.background = plates.string();
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(plates.string()), std::string::npos) << message;
  EXPECT_NE(message.find(FrameName(32)), std::string::npos) << message;
  EXPECT_NE(message.find("1 background plate(s) missing"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(o.output / FrameName(0)));
  // Frames 0-9 reach frame 30 at most (frame 0's window, shifted at the video's start, is 0-30):
  // they do not need it.
  o = SynthCommand("missing_plate", "0:10", 2);
  o.synth.temporal_filter.radius = 15;
  o.background = plates.string();
  EXPECT_EQ(RunSynth(o)["frames"], 10);
}

TEST_F(SynthTest, BackgroundOfTheWrongSizeIsAnInputError) {
  const fs::path file = *dir_ / "small_background.png";
  cv::imwrite(file.string(), cv::Mat(kHeight / 2, kWidth / 2, CV_8UC3, cv::Scalar(10, 20, 30)));
  SynthCommandOptions o = SynthCommand("bad_background", "0:1", 1);
  o.background = file.string();
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("160x120"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(o.output / FrameName(0)));

  // The same through the library: a plate of another size for one frame.
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Synthesizer synth(SynthOptions{}, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
  EXPECT_THROW(synth.SynthesizeFrame(0, cv::Mat(kHeight, kWidth + 2, CV_8UC3)), InputError);
}

}  // namespace
}  // namespace vbc::synth_test
