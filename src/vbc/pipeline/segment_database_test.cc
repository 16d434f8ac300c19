// `vbc db segment` on small studio captures: masks from the stored plates close to the studio's
// exact ones, better with the tracked mesh as prior, a temporal median when there are no plates,
// and bad input (a plate of the wrong size, a missing plate, --prior on without a tracking).
#include "vbc/pipeline/segment_database.h"

#include <gtest/gtest.h>

#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/database/plate_files.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/studio/appearance.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

class SegmentDatabaseTest : public testing::SampleActorTest {
 protected:
  static SegmentDatabaseOptions Quiet() {
    SegmentDatabaseOptions o;
    o.quiet = true;
    return o;
  }
  // Every mask of the database, in (sequence, frame, camera) order.
  static std::vector<cv::Mat> Masks(const fs::path& folder) {
    const Database db = Database::Open(folder);
    std::vector<cv::Mat> masks;
    for (const SequenceInfo& s : db.Sequences())
      for (int f = 0; f < s.num_frames; ++f)
        for (int c = 0; c < db.NumCameras(); ++c) masks.push_back(db.ReadMask(s.id, f, c));
    return masks;
  }
  static double MeanIou(const std::vector<cv::Mat>& a, const std::vector<cv::Mat>& b) {
    EXPECT_EQ(a.size(), b.size());
    double sum = 0;
    for (size_t i = 0; i < a.size(); ++i) {
      const double united = cv::countNonZero(a[i] | b[i]);
      sum += united > 0 ? cv::countNonZero(a[i] & b[i]) / united : 1.0;
    }
    return sum / a.size();
  }
};

TEST_F(SegmentDatabaseTest, MasksFromTheStudioPlatesMatchTheExactMasksAndThePriorHelps) {
  const fs::path db_folder = testing::CaptureSmallDatabase(*actor_, "segment_plates", {"builtin:punch"}, /*untracked=*/false);
  const std::vector<cv::Mat> exact = Masks(db_folder);
  // The capture stored one plate per camera.
  {
    const Database db = Database::Open(db_folder);
    for (int c = 0; c < db.NumCameras(); ++c) EXPECT_FALSE(db.ReadPlate(c).empty()) << c;
  }
  SegmentDatabaseOptions no_prior = Quiet();
  no_prior.prior = PriorMode::kOff;
  const SegmentDatabaseSummary plain = SegmentDatabase(no_prior, db_folder);
  EXPECT_EQ(plain.plates, "stored");
  ASSERT_EQ(plain.sequences.size(), 1u);
  EXPECT_FALSE(plain.sequences[0].used_prior);
  EXPECT_TRUE(plain.sequences[0].cameras_without_actor.empty());
  const double iou_plain = MeanIou(Masks(db_folder), exact);
  EXPECT_GT(iou_plain, 0.90);
  EXPECT_NEAR(plain.sequences[0].mean_change_iou, iou_plain, 1e-9);  // the old masks were the exact ones

  // The database is tracked (its capture's poses, 1 cm noise): auto uses the mesh as prior.
  const SegmentDatabaseSummary refined = SegmentDatabase(Quiet(), db_folder);
  EXPECT_TRUE(refined.sequences[0].used_prior);
  const double iou_refined = MeanIou(Masks(db_folder), exact);
  EXPECT_GT(iou_refined, 0.92);
  EXPECT_GE(iou_refined, iou_plain - 0.005);
  // The main light, from the shadows the tracked actor casts: the studio's key light.
  ASSERT_TRUE(refined.main_light.contains("direction"));
  const std::vector<double> d = refined.main_light["direction"].get<std::vector<double>>();
  const Vec3d key = StudioOptions{}.key.direction_to_light.cast<double>().normalized();
  EXPECT_LT(std::acos(std::clamp(Vec3d(d[0], d[1], d[2]).dot(key), -1.0, 1.0)) * 180 / M_PI, 8.0);
  // The record of how the masks were made, and a database that still verifies.
  const Database db = Database::Open(db_folder);
  const auto records = db.Segmentations();
  ASSERT_EQ(records.size(), 1u);
  EXPECT_EQ(records[0].second["plates"], "stored");
  EXPECT_TRUE(records[0].second["summary"]["used_prior"].get<bool>());
  EXPECT_TRUE(records[0].second.contains("main_light"));
  EXPECT_TRUE(VerifyDatabase(db_folder, VerifyOptions{}).ok());
}

TEST_F(SegmentDatabaseTest, WithoutPlatesATemporalMedianOfAMovingActorStandsIn) {
  const fs::path db_folder = testing::CaptureSmallDatabase(*actor_, "segment_median", {"builtin:walk", "builtin:kick"});
  const std::vector<cv::Mat> exact = Masks(db_folder);
  // The backdrop colour a synthesis takes from the database: its plates', else its images' outside
  // the masks (about the same), else none.
  const std::optional<cv::Vec3b> from_plates = BackgroundColour(Database::Open(db_folder));
  fs::remove_all(db_folder / "plates");
  const std::optional<cv::Vec3b> from_images = BackgroundColour(Database::Open(db_folder));
  ASSERT_TRUE(from_plates && from_images);
  EXPECT_LT(cv::norm(cv::Vec3d(*from_plates) - cv::Vec3d(*from_images)), 12.0);
  SegmentDatabaseOptions o = Quiet();
  o.median_frames = 6;
  const SegmentDatabaseSummary summary = SegmentDatabase(o, db_folder);
  EXPECT_EQ(summary.plates, "median");
  EXPECT_EQ(summary.sequences.size(), 2u);
  EXPECT_FALSE(summary.sequences[0].used_prior);  // untracked
  // Six frames of an actor who stays in the middle of the studio: where he is in at most two of
  // them, the median is the background, and there the masks must find most of him (those pixels
  // are his limbs' ends, often cut off from the rest of him, which the median holds); away from
  // every frame's actor and shadow they must find nothing.
  const std::vector<cv::Mat> masks = Masks(db_folder);
  const int num_cameras = Database::Open(db_folder).NumCameras();
  int64_t findable = 0, found = 0, outside = 0, false_positive = 0;
  for (int c = 0; c < num_cameras; ++c) {
    cv::Mat count = cv::Mat::zeros(exact[c].size(), CV_8UC1), ever = cv::Mat::zeros(exact[c].size(), CV_8UC1);
    for (size_t v = c; v < exact.size(); v += num_cameras) {
      count += exact[v] / 255;
      ever |= exact[v];
    }
    for (size_t v = c; v < exact.size(); v += num_cameras) {
      const cv::Mat rare = exact[v] & (count <= 2);
      findable += cv::countNonZero(rare);
      found += cv::countNonZero(rare & masks[v]);
      outside += cv::countNonZero(ever == 0);
      false_positive += cv::countNonZero(masks[v] & (ever == 0));
    }
  }
  ASSERT_GT(findable, 1000);
  EXPECT_GT(static_cast<double>(found) / findable, 0.6);
  EXPECT_LT(static_cast<double>(false_positive) / outside, 0.002);
  // Neither plates nor a segmentation: no colour to take.
  testing::OverwriteMasks(db_folder, -1, 255);
  EXPECT_FALSE(BackgroundColour(Database::Open(db_folder)).has_value());
}

// An actor who stays in one place (punching) is in most frames of a temporal median. With his
// 2D keypoints kept in the database (here his true joints projected, in COCO's order, and a
// second, less confident "person" far to the side) the median leaves the people out and his keypoints' region is
// the prior: the masks come much closer to the exact ones.
TEST_F(SegmentDatabaseTest, KeptKeypointsLeaveTheActorOutOfTheMedianAndGuideTheMasks) {
  const fs::path db_folder = testing::CaptureSmallDatabase(*actor_, "segment_keypoints", {"builtin:punch"}, true, 0.01, "12");
  const std::vector<cv::Mat> exact = Masks(db_folder);
  fs::remove_all(db_folder / "plates");
  SegmentDatabaseOptions o = Quiet();
  o.median_frames = 12;
  const SegmentDatabaseSummary plain = SegmentDatabase(o, db_folder);
  EXPECT_EQ(plain.plates, "median");
  EXPECT_EQ(plain.sequences[0].prior, "none");
  const double plain_iou = MeanIou(Masks(db_folder), exact);

  using C = CanonicalJoint;
  // COCO-18 points 1..13 from canonical joints (0 = nose from the head joint; eyes, ears missing).
  const C coco[14] = {C::kHead, C::kNeck, C::kRightShoulder, C::kRightElbow, C::kRightWrist, C::kLeftShoulder, C::kLeftElbow,
                      C::kLeftWrist, C::kRightHip, C::kRightKnee, C::kRightAnkle, C::kLeftHip, C::kLeftKnee, C::kLeftAnkle};
  const fs::path dir = db_folder.parent_path() / "pose";
  fs::remove_all(dir);
  {
    const Database db = Database::Open(db_folder);
    const SequenceInfo s = db.Sequences()[0];
    for (int c = 0; c < db.NumCameras(); ++c) {
      fs::create_directories(dir / db.Cameras()[c].name);
      for (int f = 0; f < s.num_frames; ++f) {
        const JointArrayF joints = *db.LoadFrameJoints(s.id, f, PoseKind::kTrue);
        std::string actor, other;
        for (int k = 0; k < 18; ++k) {
          Vec2d p(0, 0);
          double confidence = 0;
          if (k < 14 && db.Cameras()[c].Project(joints[static_cast<int>(coco[k])].cast<double>(), &p)) confidence = 0.9;
          actor += fmt::format("{}{:.2f}, {:.2f}, {}", k ? ", " : "", p.x(), p.y(), confidence);
          other += fmt::format("{}{:.2f}, {:.2f}, {}", k ? ", " : "", confidence > 0 ? p.x() * 0.3 + 2 : 0, p.y(), confidence * 0.7);
        }
        std::ofstream(dir / db.Cameras()[c].name / fmt::format("{}_{:012d}_keypoints.json", db.Cameras()[c].name, f))
            << "{\"people\": [{\"pose_keypoints_2d\": [" << other << "]}, {\"pose_keypoints_2d\": [" << actor << "]}]}";
      }
    }
  }
  StoreKeypoints(dir, "punch_dir000", db_folder);
  const SegmentDatabaseSummary guided = SegmentDatabase(o, db_folder);
  EXPECT_EQ(guided.plates, "median-keypoints");
  EXPECT_EQ(guided.sequences[0].prior, "keypoints");
  const double guided_iou = MeanIou(Masks(db_folder), exact);
  EXPECT_GT(guided_iou, plain_iou + 0.1) << plain_iou;
  EXPECT_GT(guided_iou, 0.8) << plain_iou;
  std::printf("plain %.3f guided %.3f\n", plain_iou, guided_iou);
  // --prior off: the plate still leaves the people out, the masks are the subtraction's.
  o.prior = PriorMode::kOff;
  const SegmentDatabaseSummary off = SegmentDatabase(o, db_folder);
  EXPECT_EQ(off.plates, "median-keypoints");
  EXPECT_EQ(off.sequences[0].prior, "none");
}

TEST_F(SegmentDatabaseTest, RejectsBadPlatesAndAPriorWithoutATracking) {
  const fs::path db_folder = testing::CaptureSmallDatabase(*actor_, "segment_bad", {"builtin:punch"});
  const std::vector<cv::Mat> before = Masks(db_folder);
  const fs::path plates = db_folder.parent_path() / "plates_given";
  fs::create_directories(plates);
  const Database db = Database::Open(db_folder);
  for (int c = 0; c < db.NumCameras(); ++c)
    cv::imwrite((plates / (db.Cameras()[c].name + ".png")).string(), db.ReadPlate(c));
  // A plate of the wrong size: the error names the file and both sizes; no mask changed.
  cv::imwrite((plates / "c2.png").string(), cv::Mat(50, 60, CV_8UC3, cv::Scalar(90, 90, 90)));
  SegmentDatabaseOptions o = Quiet();
  o.background = plates;
  try {
    SegmentDatabase(o, db_folder);
    FAIL() << "a wrong-size plate was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c2.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("60x50"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("240x180"), std::string::npos) << e.what();
  }
  // A camera without a plate.
  fs::remove(plates / "c2.png");
  EXPECT_THROW(SegmentDatabase(o, db_folder), InputError);
  EXPECT_EQ(MeanIou(Masks(db_folder), before), 1.0);
  // The prior asked for, but the database is untracked.
  SegmentDatabaseOptions prior = Quiet();
  prior.prior = PriorMode::kOn;
  EXPECT_THROW(SegmentDatabase(prior, db_folder), InputError);
  // An unknown sequence, and bad option names.
  SegmentDatabaseOptions unknown = Quiet();
  unknown.sequences = {"nope"};
  EXPECT_THROW(SegmentDatabase(unknown, db_folder), InputError);
  EXPECT_THROW(PriorModeFromName("sometimes"), InputError);
  EXPECT_EQ(PriorModeFromName("off"), PriorMode::kOff);
}

}  // namespace
}  // namespace vbc
