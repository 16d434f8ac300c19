#include "vbc/retrieval/plan_view.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <tuple>
#include <sstream>

#include "vbc/retrieval/plan_io.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::InputErrorMessage;
using testing::TempDir;

Json Ref(const std::string& sequence, int sequence_id, int frame, const std::string& camera,
         int camera_index) {
  return {{"db_sequence", sequence},
          {"db_sequence_id", sequence_id},
          {"frame", frame},
          {"camera", camera},
          {"camera_index", camera_index}};
}
Json Walk(int frame) { return Ref("walk_dir000", 0, frame, "cam02", 2); }
Json Run(int frame) { return Ref("run_dir000", 1, frame, "cam05", 5); }

// 40 target frames: sequence 0 (walk_dir000 cam02) over 0..14, sequence 1 (run_dir000 cam05)
// over 15..29 with transition window [11, 19), then frame-to-sequence 30..39 in two holds of five
// frames: walk frame 120 held over 30..34, run frame 60 over 35..39.
Json SyntheticPlan() {
  Json plan;
  plan["format"] = "vbc-plan";
  plan["version"] = 1;
  plan["database"] = "/abs/db";
  plan["query"] = "/abs/query.json";
  plan["summary"] = {{"frames", 40},
                     {"seq_to_seq_frames", 30},
                     {"frame_to_seq_frames", 10},
                     {"ms_per_frame", 0.25},
                     {"stage_ms", {{"candidates", 7.5}, {"matching", 2.5}}}};
  Json s0 = Walk(100), s1 = Run(40);
  s0.erase("frame"), s1.erase("frame");
  s0.update({{"index", 0},
             {"target_first", 0},
             {"target_last", 14},
             {"length", 15},
             {"lambda", 1.5e-4},
             {"e_dis", 0.12},
             {"mean_rank", 3.2},
             {"db_first_frame", 100},
             {"db_last_frame", 114}});
  s1.update({{"index", 1},
             {"target_first", 15},
             {"target_last", 29},
             {"length", 15},
             {"lambda", 2.5e-4},
             {"e_dis", 0.2},
             {"mean_rank", 4.1},
             {"db_first_frame", 40},
             {"db_last_frame", 54}});
  plan["sequences"] = {s0, s1};
  plan["transitions"] = {{{"index", 0}, {"from", 0}, {"to", 1}, {"at", 15}, {"window", {11, 19}}}};
  Json frames = Json::array();
  for (int t = 0; t < 40; ++t) {
    Json f;
    f["target"] = t;
    const bool seq = t < 30;
    f["how"] = seq ? "sequence_to_sequence" : "frame_to_sequence";
    f["sequence"] = t < 15 ? Json(0) : t < 30 ? Json(1) : Json(nullptr);
    f["hold_start"] = seq ? Json(nullptr) : Json(t < 35 ? 30 : 35);
    Json match = t < 15 ? Walk(100 + t) : t < 30 ? Run(40 + t - 15) : t < 35 ? Walk(120) : Run(60);
    match["rank"] = 1 + t % 4;
    match["V"] = 900 - 10 * t;
    match["D"] = 0.01 * t;
    Json head = match;
    head.update({{"query_face_facets", 50}, {"hold_start", -1}});
    f["head"] = head;
    f["match"] = match;
    if (t >= 11 && t < 19) {
      const double w = (t - 11 + 0.5) / 8;
      f["transition"] = {{"index", 0},
                         {"partner", t < 15 ? Run(40 - (15 - t)) : Walk(114 + (t - 14))},
                         {"partner_weight", t < 15 ? w : 1 - w}};
    } else {
      f["transition"] = nullptr;
    }
    frames.push_back(f);
  }
  plan["frames"] = frames;
  return plan;
}

Plan Parsed(const Json& plan) { return PlanFromJson(plan, "plan"); }

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

cv::Vec3b ToVec(const cv::Scalar& c) { return cv::Vec3b(c[0], c[1], c[2]); }

TEST(PlanViewTest, TextNamesSequencesShareAndOneLinePerFrame) {
  const Plan plan = Parsed(SyntheticPlan());
  const std::string text = PlanText(plan, false);
  EXPECT_NE(text.find("walk_dir000"), std::string::npos) << text;
  EXPECT_NE(text.find("run_dir000"), std::string::npos) << text;
  EXPECT_NE(text.find("cam05"), std::string::npos) << text;
  // 10 frame-to-sequence frames per 30 sequence-to-sequence frames.
  EXPECT_NE(text.find("frame-to-sequence : sequence-to-sequence = 1:3.00"), std::string::npos)
      << text;
  EXPECT_NE(text.find("[11, 19)"), std::string::npos) << text;
  EXPECT_NE(text.find("100-114"), std::string::npos) << text;  // db frames of sequence 0
  // The two holds with their held sources.
  EXPECT_NE(text.find("held walk_dir000 cam02 frame 120"), std::string::npos) << text;
  EXPECT_NE(text.find("held run_dir000 cam05 frame 60"), std::string::npos) << text;
  EXPECT_NE(text.find("candidates 7.5"), std::string::npos) << text;

  // Per frame: a title, a column header and one line per target frame more.
  const std::string detailed = PlanText(plan, true);
  EXPECT_EQ(CountLines(detailed) - CountLines(text), 40 + 3);  // + the blank separator line
  EXPECT_NE(detailed.find("T0 run_dir000 cam05 frame 36 w=0.06"), std::string::npos) << detailed;
  std::istringstream lines(detailed);
  int frame_lines = 0;
  for (std::string line; std::getline(lines, line);)
    frame_lines += line.find("f2s h3") != std::string::npos;  // holds 30 and 35
  EXPECT_EQ(frame_lines, 10);
}

TEST(PlanViewTest, TimelineColoursFramesBySourceAndHatchesFrameToSequence) {
  const Plan plan = Parsed(SyntheticPlan());
  const PlanTimelineOptions options;
  const cv::Mat image = DrawPlanTimeline(options, plan);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.type(), CV_8UC3);
  EXPECT_GE(image.cols, 40);
  const PlanTimelineLayout layout = LayoutPlanTimeline(options, plan);
  EXPECT_EQ(image.size(), layout.size);
  EXPECT_GE(layout.plot_width, 1200);  // automatic width
  EXPECT_LE(layout.plot_width, 2000);

  const cv::Scalar walk = PlanSourceColour(plan, 0, 2), run = PlanSourceColour(plan, 1, 5);
  EXPECT_GT(cv::norm(walk - run), 60) << walk << " vs " << run;
  EXPECT_EQ(PlanSourceColour(plan, 0, 2), walk);  // deterministic

  // Body (match) row, away from the outline and the label: the colour of the frame's source.
  const int y = layout.match_row.y + layout.match_row.height / 4;
  EXPECT_EQ(image.at<cv::Vec3b>(y, layout.FrameCentreX(5)), ToVec(walk));
  EXPECT_EQ(image.at<cv::Vec3b>(y, layout.FrameCentreX(20)), ToVec(run));
  EXPECT_NE(image.at<cv::Vec3b>(y, layout.FrameCentreX(5)),
            image.at<cv::Vec3b>(y, layout.FrameCentreX(20)));
  // Head row: same sources as the match here.
  const int head_y = layout.head_row.y + layout.head_row.height / 2;
  EXPECT_EQ(image.at<cv::Vec3b>(head_y, layout.FrameCentreX(5)), ToVec(walk));
  EXPECT_EQ(image.at<cv::Vec3b>(head_y, layout.FrameCentreX(37)), ToVec(run));
  // The left edge of target frame t's column, where ticks and gaps are drawn.
  auto frame_x = [&](int t) {
    return layout.plot_left + static_cast<int>(std::lround(t * layout.pixels_per_frame));
  };
  // Where the head source changes (walk to run at frame 15, the held frames at 30 and 35), a white
  // gap; the first change gets one too.
  for (int t : {15, 30, 35}) {
    EXPECT_EQ(image.at<cv::Vec3b>(head_y, frame_x(t)), cv::Vec3b(255, 255, 255)) << "frame " << t;
  }

  // Frame-to-sequence columns look different from sequence columns: a sequence frame's column is
  // one colour, a held frame's column (same source as sequence 0) is hatched, i.e. several.
  auto colours_in_column = [&](int target) {
    std::set<std::tuple<int, int, int>> colours;
    const int x = layout.FrameCentreX(target);
    for (int yy = layout.match_row.y + 2; yy < layout.match_row.br().y - 2; ++yy) {
      const cv::Vec3b c = image.at<cv::Vec3b>(yy, x);
      colours.insert({c[0], c[1], c[2]});
    }
    return colours;
  };
  EXPECT_EQ(colours_in_column(3).size(), 1u);
  EXPECT_GE(colours_in_column(32).size(), 2u);
  EXPECT_TRUE(colours_in_column(32).count({walk[0], walk[1], walk[2]}));
  // The hold boundary at frame 35 is a dark tick.
  const cv::Vec3b tick = image.at<cv::Vec3b>(y, frame_x(35));
  EXPECT_LT(std::max({tick[0], tick[1], tick[2]}), 90) << tick;
  // The transition window holds blends of the two sources; outside it the row stays white.
  const int tr_y = layout.transition_row.y + layout.transition_row.height / 2 + 1;
  EXPECT_NE(image.at<cv::Vec3b>(tr_y, layout.FrameCentreX(14)), cv::Vec3b(255, 255, 255));
  EXPECT_EQ(image.at<cv::Vec3b>(tr_y, layout.FrameCentreX(5)), cv::Vec3b(255, 255, 255));
}

TEST(PlanViewTest, WritesDecodablePngAtomically) {
  const Plan plan = Parsed(SyntheticPlan());
  const auto path = TempDir("plan_view") / "timeline.png";
  std::filesystem::remove(path);
  WritePlanTimeline(PlanTimelineOptions(), plan, path);
  const cv::Mat read = cv::imread(path.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(read.empty()) << path;
  const cv::Mat drawn = DrawPlanTimeline(PlanTimelineOptions(), plan);
  ASSERT_EQ(read.size(), drawn.size());
  EXPECT_LE(cv::norm(read, drawn, cv::NORM_INF), 1);
  for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << entry.path();
  EXPECT_NE(InputErrorMessage([&] {
              WritePlanTimeline(PlanTimelineOptions(), plan, path.parent_path() / "t.bmp");
            }).find("t.bmp"),
            std::string::npos);
}

TEST(PlanViewTest, HandlesOneFrameAndTenThousandFrames) {
  const Json base = SyntheticPlan();
  for (int n : {1, 10000}) {
    Json plan = base;
    plan["sequences"] = Json::array();
    plan["transitions"] = Json::array();
    Json frames = Json::array();
    for (int t = 0; t < n; ++t) {
      Json f = base["frames"][30 + t % 10];
      f["target"] = t;
      f["hold_start"] = t - t % 5;
      f["match"]["V"] = 500 + (t * 37) % 300;
      frames.push_back(f);
    }
    plan["frames"] = frames;
    plan["summary"]["frames"] = n;
    const Plan parsed = Parsed(plan);
    for (int ppf : {0, 3}) {
      PlanTimelineOptions options;
      options.pixels_per_frame = ppf;
      const cv::Mat image = DrawPlanTimeline(options, parsed);
      ASSERT_FALSE(image.empty());
      EXPECT_LE(image.cols, 4000) << n << " frames";
      if (ppf == 0) {
        EXPECT_GE(image.cols, 1200) << n << " frames";
      }
    }
    EXPECT_NE(PlanText(parsed, false).find("no sequence-to-sequence frames"), std::string::npos);
  }
}

TEST(PlanViewTest, MalformedPlanThrowsInputError) {
  Json plan = SyntheticPlan();
  plan.erase("frames");
  EXPECT_THROW(Parsed(plan), InputError);
  EXPECT_NE(InputErrorMessage([&] { Parsed(plan); }).find("frames"), std::string::npos);

  Json bad_how = SyntheticPlan();
  bad_how["frames"][7]["how"] = "sideways";
  EXPECT_NE(InputErrorMessage([&] { Parsed(bad_how); }).find("frames[7]"), std::string::npos);
  Json no_camera = SyntheticPlan();
  no_camera["frames"][3]["match"].erase("camera_index");
  EXPECT_NE(InputErrorMessage([&] { Parsed(no_camera); }).find("frames[3].match"), std::string::npos);
  Json bad_sequence = SyntheticPlan();
  bad_sequence["frames"][3]["sequence"] = 2;  // the plan has 2 sequences
  EXPECT_NE(InputErrorMessage([&] { Parsed(bad_sequence); }).find("frames[3]"), std::string::npos);
  Json bad_range = SyntheticPlan();
  bad_range["sequences"][1]["target_last"] = 40;  // 40 target frames
  EXPECT_NE(InputErrorMessage([&] { Parsed(bad_range); }).find("sequences[1]"), std::string::npos);

  PlanTimelineOptions options;
  options.row_height = 5;
  EXPECT_NE(InputErrorMessage([&] { DrawPlanTimeline(options, Parsed(SyntheticPlan())); }).find("row_height"),
            std::string::npos);
  // The image's path is named when it cannot be drawn, and nothing is written.
  const auto path = TempDir("plan_view") / "malformed.png";
  std::filesystem::remove(path);
  EXPECT_NE(InputErrorMessage([&] { WritePlanTimeline(options, Parsed(SyntheticPlan()), path); }).find(path.string()),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(path));
}

// What vbc writes is read back as it was: the plan's file does not change by a round trip.
TEST(PlanViewTest, PlanRoundTripsThroughItsJson) {
  Json plan = SyntheticPlan();
  const Json written = PlanToJson(Parsed(plan));
  EXPECT_EQ(PlanToJson(Parsed(written)), written);
  // What the synthetic plan has is kept (what it lacks is written as absent: null, [] or left
  // out), and the summary's counts are computed on writing.
  for (const char* key : {"sequences", "database", "query"}) EXPECT_EQ(written[key], plan[key]) << key;
  for (int t : {0, 12, 33}) {
    Json match = written["frames"][t]["match"], expected = plan["frames"][t]["match"];
    EXPECT_NEAR(match["D"].get<double>(), expected["D"].get<double>(), 1e-7) << t;  // D is a float
    match.erase("D"), expected.erase("D");
    EXPECT_EQ(match, expected) << t;
    EXPECT_EQ(written["frames"][t]["transition"], plan["frames"][t]["transition"]) << t;
    EXPECT_EQ(written["frames"][t]["hold_start"], plan["frames"][t]["hold_start"]) << t;
  }
  EXPECT_EQ(written["transitions"][0]["window"], plan["transitions"][0]["window"]);
  EXPECT_EQ(written["summary"]["holds"], 2);
  EXPECT_EQ(written["summary"]["seq_to_seq_frames"], 30);
}

}  // namespace
}  // namespace vbc
