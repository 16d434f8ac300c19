// `vbc db check-tracking` with known answers: a studio capture whose tracked poses are its true
// poses, keypoints written 3 px off the projected joints (and a bystander elsewhere), markers
// 2 cm off the joints.
#include "vbc/pipeline/tracking_check.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/tracking/keypoints_io.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

TEST(TrackingCheck, KnownOffsetsOfKeypointsAndMarkersAreMeasured) {
  if (!fs::exists(SampleActorOptions{}.mesh_file)) GTEST_SKIP() << "human.zae absent (install assimp-testmodels)";
  const Actor actor = BuildSampleActor(SampleActorOptions{}, nullptr);
  const fs::path db_folder = testing::CaptureSmallDatabase(actor, "check_tracking", {"builtin:punch"}, /*untracked=*/false, /*noise_m=*/0);
  const fs::path dir = db_folder.parent_path();
  const Database db = Database::Open(db_folder);
  const SequenceInfo sequence = db.Sequences()[0];
  const std::vector<KeypointJoint> map = CanonicalKeypointMap(KeypointModel::kBody25);
  const Vec2d offset(3, 0);
  std::ofstream trc(dir / "markers.trc");
  trc << "PathFileType\t4\t(X/Y/Z)\tmarkers.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
      << "30\t30\t" << sequence.num_frames << "\t3\tm\t30\t1\t" << sequence.num_frames << "\nFrame#\tTime\tLKnee\t\t\tRWrist\t\t\tNeck\t\t\n"
      << "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n\n";
  using C = CanonicalJoint;
  for (int f = 0; f < sequence.num_frames; ++f) {
    const auto joints = db.LoadFrameJoints(sequence.id, f, PoseKind::kTracked);
    ASSERT_TRUE(joints);
    trc << f + 1 << "\t" << f / 30.0;
    for (C c : {C::kLeftKnee, C::kRightWrist, C::kNeck}) {
      const Vec3d p = (*joints)[static_cast<int>(c)].cast<double>() + Vec3d(0, 0.02, 0);
      trc << "\t" << p.x() << "\t" << p.y() << "\t" << p.z();
    }
    trc << "\n";
    for (int c = 0; c < db.NumCameras(); ++c) {
      const Camera& camera = db.Cameras()[c];
      // BODY_25: every keypoint a canonical joint stands for, at the joint's projection + offset.
      std::vector<double> person(75, 0.0), bystander(75, 0.0);
      for (const KeypointJoint& k : map) {
        Vec2d p;
        ASSERT_TRUE(camera.Project((*joints)[k.canonical].cast<double>(), &p));
        for (int i : k.keypoints) {
          if (person[3 * i + 2] > 0) continue;  // the pelvis' hips are the hips' own
          person[3 * i] = p.x() + offset.x(), person[3 * i + 1] = p.y() + offset.y(), person[3 * i + 2] = 0.8;
          bystander[3 * i] = p.x() + 90, bystander[3 * i + 1] = p.y(), bystander[3 * i + 2] = 0.95;
        }
      }
      Json json = {{"version", 1.3}, {"people", Json::array()}};
      for (const auto& pts : {bystander, person}) json["people"].push_back({{"pose_keypoints_2d", pts}});
      fs::create_directories(dir / "keypoints" / camera.name);
      std::ofstream(dir / "keypoints" / camera.name / fmt::format("{}_{:012d}_keypoints.json", camera.name, f)) << json.dump();
    }
  }
  trc.close();
  TrackingCheckOptions options;
  options.keypoints_dir = dir / "keypoints";
  options.keypoint_model = "body_25";
  options.markers_file = dir / "markers.trc";
  options.markers_up = "y";
  const TrackingCheck check = CheckTracking(options, db_folder);
  EXPECT_EQ(check.frames, sequence.num_frames);
  // The tracked person, not the more confident bystander; the pelvis (mid of the hips' keypoints)
  // is the one joint off by more than the offset.
  EXPECT_NEAR(check.median_px, 3.0, 1e-3);
  ASSERT_EQ(check.cameras.size(), static_cast<size_t>(db.NumCameras()));
  for (const auto& c : check.cameras) EXPECT_NEAR(c.median_px, 3.0, 1e-3) << c.name;
  EXPECT_EQ(check.marker_frames, sequence.num_frames);
  EXPECT_NEAR(check.marker_mean_cm, 2.0, 1e-3);
  EXPECT_NEAR(check.marker_per_joint_mean_cm[static_cast<int>(C::kRightWrist)], 2.0, 1e-3);
  EXPECT_TRUE(std::isnan(check.marker_per_joint_mean_cm[static_cast<int>(C::kHead)]));
  EXPECT_NE(check.ToText().find("median 3.0 px"), std::string::npos) << check.ToText();
  EXPECT_EQ(check.ToJson()["markers"]["frames"], sequence.num_frames);

  // Bad requests name what is wrong.
  EXPECT_THROW(CheckTracking(TrackingCheckOptions{}, db_folder), InputError);
  TrackingCheckOptions wrong = options;
  wrong.sequence = "nope";
  EXPECT_THROW(CheckTracking(wrong, db_folder), InputError);
  const fs::path untracked = testing::CaptureSmallDatabase(actor, "check_untracked", {"builtin:wave"});
  EXPECT_THROW(CheckTracking(options, untracked), InputError);
}

}  // namespace
}  // namespace vbc
