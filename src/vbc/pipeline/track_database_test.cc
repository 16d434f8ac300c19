// `vbc track` on small untracked studio captures: poses written for retrieval, resume and
// --replace, and bad input (no masks, a camera that sees nothing, bystanders' keypoints, a
// template without canonical joints).
#include "vbc/pipeline/track_database.h"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/pipeline/pose_export.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/pipeline/track_inputs.h"
#include "vbc/pipeline/tracking_overlay.h"
#include "vbc/tracking/pose_parameters.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

class TrackDatabaseTest : public testing::SampleActorTest {
 protected:
  fs::path Capture(const std::string& name, std::vector<std::string> motions, bool untracked = true) {
    return testing::CaptureSmallDatabase(*actor_, "track_" + name, std::move(motions), untracked);
  }
  static void OverwriteMasks(const fs::path& db_folder, int camera, uint8_t value) {
    testing::OverwriteMasks(db_folder, camera, value);
  }
  static TrackDatabaseOptions Quiet() {
    TrackDatabaseOptions o;
    o.quiet = true;
    return o;
  }
  // Quiet() with a brief tracker (one outer iteration, no optical flow, no backward pass, two root
  // orientations searched): for the tests of what is written where, not of how well it fits.
  static TrackDatabaseOptions QuietAndBrief() {
    TrackDatabaseOptions o = Quiet();
    o.tracker.outer_iterations = 1;
    o.tracker.solver_iterations = 4;
    o.tracker.flow_points_per_camera = 0;
    o.tracker.backward_pass = false;
    o.tracker.search_orientations = 2;
    return o;
  }
  // Quiet(), with the studio's true joints as marker targets, as another tool's poses would be
  // given (vbc's own poses JSON).
  static TrackDatabaseOptions QuietWithTrueMarkers(const fs::path& db_folder) {
    PoseExportOptions export_options;
    export_options.which = PoseKind::kTrue;
    const fs::path poses = db_folder.parent_path() / "true_poses.json";
    ExportDatabasePoses(export_options, db_folder, poses);
    TrackDatabaseOptions o = Quiet();
    o.markers_file = poses;
    return o;
  }
};

TEST_F(TrackDatabaseTest, KeypointsKeptInTheDatabaseAreCheckedAndUsedByDefault) {
  const fs::path db_folder = Capture("stored_keypoints", {"builtin:punch"});
  // An OpenPose-style folder (Pose2Sim naming) with one BODY_25 person per frame and camera.
  const fs::path dir = db_folder.parent_path() / "pose";
  fs::remove_all(dir);
  std::string points;
  for (int k = 0; k < 25; ++k) points += fmt::format("{}{}, {}, 0.8", k ? ", " : "", 100 + k, 80 + k);
  for (int c = 0; c < 6; ++c) {
    fs::create_directories(dir / fmt::format("c{}_json", c));
    for (int f = 0; f < 3; ++f)
      std::ofstream(dir / fmt::format("c{}_json", c) / fmt::format("c{}.{:04d}.json", c, f))
          << "{\"people\": [{\"pose_keypoints_2d\": [" << points << "]}]}";
  }
  StoreKeypoints(dir, "punch_dir000", db_folder);
  const fs::path kept = StoredKeypoints(db_folder, "punch_dir000");
  ASSERT_FALSE(kept.empty());
  EXPECT_TRUE(fs::exists(kept / "c3_json" / "c3.0002.json"));
  // Without --keypoints the tracker reads the kept ones.
  const Database db = Database::Open(db_folder);
  const TrackInputs inputs = LoadTrackInputs(Quiet(), *actor_, db);
  EXPECT_EQ(inputs.keypoints.size(), 3u);
  // Keypoints for fewer frames than the images: the error names the camera and the frame.
  fs::remove(dir / "c1_json" / "c1.0002.json");
  try {
    StoreKeypoints(dir, "punch_dir000", db_folder);
    FAIL() << "keypoints for fewer frames were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(kept / "c1_json" / "c1.0002.json"));  // the kept copy is untouched
}

TEST_F(TrackDatabaseTest, TracksFromAnotherToolsPosesGivenAsMarkers) {
  // vbc's own poses JSON (here the studio's true joints, as another tool would give them) as the
  // marker term's targets, without any segmentation: the markers alone place the body.
  const fs::path db_folder = Capture("json_markers", {"builtin:punch"});
  const TrackDatabaseOptions o = QuietWithTrueMarkers(db_folder);
  const fs::path poses = o.markers_file;
  OverwriteMasks(db_folder, -1, 255);  // no segmentation
  const TrackDatabaseSummary summary = TrackDatabase(o, db_folder);
  EXPECT_TRUE(summary.database_tracked);
  const TrackingErrorSummary errors = TrackingErrors(db_folder);
  for (CanonicalJoint j : {CanonicalJoint::kPelvis, CanonicalJoint::kLeftKnee, CanonicalJoint::kRightElbow})
    EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(j)], 3.0) << static_cast<int>(j);
  // A poses file of another sequence is refused, naming the sequences it has.
  Json other = ReadJsonFile(poses);
  other["sequences"].push_back(other["sequences"][0]);
  other["sequences"][0]["name"] = "a";
  other["sequences"][1]["name"] = "b";
  WriteJsonFile(poses, other);
  TrackDatabaseOptions again = Quiet();
  again.markers_file = poses;
  again.replace = true;
  EXPECT_THROW(TrackDatabase(again, db_folder), InputError);
}

// Another tool's poses as the database's tracked poses: an EasyMocap keypoints3d/ folder (here the
// true joints in COCO's order) fitted onto the actor alone, the masks left unread.
TEST_F(TrackDatabaseTest, AnotherToolsPosesBecomeTheTrackedPosesWithMarkersOnly) {
  const fs::path db_folder = Capture("markers_only", {"builtin:punch"});
  const fs::path dir = db_folder.parent_path() / "keypoints3d";
  fs::remove_all(dir);
  fs::create_directories(dir);
  using C = CanonicalJoint;
  const C coco[14] = {C::kHead, C::kNeck, C::kRightShoulder, C::kRightElbow, C::kRightWrist, C::kLeftShoulder, C::kLeftElbow,
                      C::kLeftWrist, C::kRightHip, C::kRightKnee, C::kRightAnkle, C::kLeftHip, C::kLeftKnee, C::kLeftAnkle};
  {
    const Database db = Database::Open(db_folder);
    const SequenceInfo s = db.Sequences()[0];
    for (int f = 0; f < s.num_frames; ++f) {
      const JointArrayF joints = *db.LoadFrameJoints(s.id, f, PoseKind::kTrue);
      Json points = Json::array();
      for (int k = 0; k < 18; ++k) {
        const Vec3f p = k < 14 ? joints[static_cast<int>(coco[k])] : Vec3f::Zero();
        points.push_back({p.x(), p.y(), p.z(), k < 14 ? 0.9 : 0.0});
      }
      WriteJsonFile(dir / fmt::format("{:06d}.json", f), Json::array({{{"id", 0}, {"keypoints3d", points}}}));
    }
  }
  OverwriteMasks(db_folder, -1, 0);  // masks that would say nobody is there: unread
  TrackDatabaseOptions o = Quiet();
  o.markers_file = dir;
  o.markers_only = true;
  const TrackDatabaseSummary summary = TrackDatabase(o, db_folder);
  EXPECT_TRUE(summary.database_tracked);
  EXPECT_TRUE(summary.sequences[0].cameras_never_seeing.empty());  // not looked at
  const TrackingErrorSummary errors = TrackingErrors(db_folder);
  for (C j : {C::kPelvis, C::kLeftKnee, C::kRightElbow, C::kLeftWrist})
    EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(j)], 3.0) << CanonicalJointName(j);
  TrackDatabaseOptions without = Quiet();
  without.markers_only = true;
  EXPECT_THROW(without.Check(), InputError);
  // Keypoints of another world (here 100 m above the floor; the cameras look level) project into
  // no camera: refused by name, the tracked poses kept.
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    Json frame = ReadJsonFile(e.path());
    for (Json& p : frame[0]["keypoints3d"]) p[1] = p[1].get<double>() + 100.0;
    WriteJsonFile(e.path(), frame);
  }
  TrackDatabaseOptions elsewhere = o;
  elsewhere.replace = true;
  try {
    TrackDatabase(elsewhere, db_folder);
    ADD_FAILURE() << "keypoints3d 100 m up were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keypoints3d"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("projects into any"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(Database::Open(db_folder).tracked());
}

// A database tracked with another actor than it was filmed with (here from markers alone, which is
// quick): the catalog now describes the tracking actor's skeleton, the true poses stay those of
// the filmed one. Their joints still export as JSON and are measured against; what would need the
// filmed skeleton (a BVH of the true poses, the true mesh drawn) is refused by name.
TEST_F(TrackDatabaseTest, ADatabaseTrackedWithAnotherActorKeepsItsTruePosesJoints) {
  const fs::path other = testing::SharedDataDir() / "actors/mh-male-casual/actor.glb";
  if (!fs::exists(other)) GTEST_SKIP() << other << " absent";
  const fs::path db_folder = Capture("other_actor", {"builtin:punch"});
  TrackDatabaseOptions o = QuietWithTrueMarkers(db_folder);
  const fs::path before = o.markers_file;
  o.actor_file = other;
  o.markers_only = true;
  ASSERT_TRUE(TrackDatabase(o, db_folder).database_tracked);
  ASSERT_TRUE(fs::exists(db_folder / kDatabaseCapturedActorFileName));
  const fs::path after = db_folder.parent_path() / "true_after.json";
  PoseExportOptions true_json;
  true_json.which = PoseKind::kTrue;
  ExportDatabasePoses(true_json, db_folder, after);
  EXPECT_EQ(ReadJsonFile(after)["sequences"], ReadJsonFile(before)["sequences"]);
  const TrackingErrorSummary errors = TrackingErrors(db_folder);
  EXPECT_LT(errors.mean_cm, 10.0);  // another skeleton: only roughly the same joints
  // Much of it is where the two rigs put a joint: each joint's mean offset taken away, less is left.
  EXPECT_LT(errors.sequences[0].offset_removed_mean_cm, 0.7 * errors.sequences[0].mean_cm);
  PoseExportOptions true_bvh = true_json;
  true_bvh.sequence = "punch_dir000";
  const std::string bvh = testing::InputErrorMessage(
      [&] { ExportDatabasePoses(true_bvh, db_folder, db_folder.parent_path() / "true.bvh"); });
  EXPECT_NE(bvh.find(kDatabaseCapturedActorFileName), std::string::npos) << bvh;
  OverlayOptions overlay;
  overlay.true_pose = true;
  const std::string drawn = testing::InputErrorMessage(
      [&] { WriteTrackingOverlays(overlay, db_folder, db_folder.parent_path() / "overlay_true"); });
  EXPECT_NE(drawn.find(kDatabaseCapturedActorFileName), std::string::npos) << drawn;
}

TEST_F(TrackDatabaseTest, TracksFromImagesAndKeypointsAtHalfTheirSize) {
  const fs::path db_folder = Capture("half_scale", {"builtin:punch"});
  TrackDatabaseOptions o = Quiet();
  o.tracker.image_scale = 0.5;
  const TrackDatabaseSummary summary = TrackDatabase(o, db_folder);
  EXPECT_TRUE(summary.database_tracked);
  EXPECT_GT(summary.sequences[0].mean_confidence, 0.75);
  // The trunk is found at half the resolution (120x90 images) too.
  const TrackingErrorSummary errors = TrackingErrors(db_folder);
  EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(CanonicalJoint::kPelvis)], 5.0);
  EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(CanonicalJoint::kChest)], 5.0);
  // The cameras the tracker sees, and a scale out of range.
  const std::vector<Camera> half = TrackingCameras(Database::Open(db_folder).Cameras(), 0.5);
  EXPECT_EQ(half[0].width, 120);
  EXPECT_EQ(half[0].height, 90);
  o.tracker.image_scale = 1.5;
  EXPECT_THROW(o.tracker.Check(), InputError);
  // Auto: full size for a studio's small images, a 1080p video's largest side brought to 1024.
  EXPECT_EQ(ResolvedImageScale(half, 0), 1.0);
  std::vector<Camera> hd = half;
  ScaleCameraImage(1080, 1920, &hd[0]);
  EXPECT_NEAR(ResolvedImageScale(hd, 0), 1024.0 / 1920, 1e-12);
  EXPECT_EQ(TrackingCameras(hd, 0)[0].height, 1024);
  EXPECT_EQ(ResolvedImageScale(hd, 0.25), 0.25);
}

TEST_F(TrackDatabaseTest, TracksAnUntrackedCaptureForRetrievalAndLeavesOutACameraThatSeesNothing) {
  const fs::path db_folder = Capture("basic", {"builtin:punch"});
  OverwriteMasks(db_folder, 4, 0);  // camera c4 never sees the actor
  {
    const Database db = Database::Open(db_folder);
    EXPECT_FALSE(db.tracked());
    EXPECT_THROW(db.LoadAllFrameViews(), InputError);
  }
  const TrackDatabaseSummary summary = TrackDatabase(Quiet(), db_folder);
  ASSERT_EQ(summary.sequences.size(), 1u);
  EXPECT_TRUE(summary.database_tracked);
  EXPECT_EQ(summary.sequences[0].cameras_never_seeing, std::vector<std::string>{"c4"});
  EXPECT_EQ(summary.sequences[0].unobserved, 0);
  const Database db = Database::Open(db_folder);
  EXPECT_TRUE(db.tracked());
  EXPECT_EQ(db.num_facets(), actor_->mesh.num_faces());
  // Retrieval's arrays load: every frame-view has its registration and visibility.
  EXPECT_EQ(db.LoadAllFrameViews().size(), 3u * 6u);
  const int id = db.Sequences()[0].id;
  const std::vector<FrameTrackingRecord> records = db.LoadFrameTracking(id);
  ASSERT_EQ(records.size(), 3u);
  for (const FrameTrackingRecord& r : records) {
    EXPECT_GT(r.confidence, 0.8) << r.frame;
    EXPECT_LE(r.confidence, 1.0);
    EXPECT_TRUE(std::isfinite(r.residual));
  }
  // Against the truth the tracker never read: the trunk is where it is.
  const TrackingErrorSummary errors = TrackingErrors(db_folder);
  ASSERT_EQ(errors.sequences.size(), 1u);
  EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(CanonicalJoint::kPelvis)], 3.0);
  EXPECT_LT(errors.sequences[0].per_joint_mean_cm[static_cast<int>(CanonicalJoint::kChest)], 3.0);
}

TEST_F(TrackDatabaseTest, ResumesPerSequenceAndReplacesOnlyWhenAsked) {
  const fs::path db_folder = Capture("resume", {"builtin:walk", "builtin:wave"});
  const TrackDatabaseOptions quiet = QuietAndBrief();
  TrackDatabaseOptions first = quiet;
  first.sequences = {"walk_dir000"};
  const TrackDatabaseSummary a = TrackDatabase(first, db_folder);
  EXPECT_EQ(a.sequences.size(), 1u);
  EXPECT_FALSE(a.database_tracked);  // wave is not tracked yet
  EXPECT_FALSE(Database::Open(db_folder).tracked());
  // The rerun tracks what is left.
  const TrackDatabaseSummary b = TrackDatabase(quiet, db_folder);
  ASSERT_EQ(b.sequences.size(), 1u);
  EXPECT_EQ(b.sequences[0].name, "wave_dir000");
  EXPECT_EQ(b.skipped, std::vector<std::string>{"walk_dir000"});
  EXPECT_TRUE(b.database_tracked);
  // Nothing left: a rerun changes nothing; --replace tracks all again.
  EXPECT_TRUE(TrackDatabase(quiet, db_folder).sequences.empty());
  TrackDatabaseOptions replace = quiet;
  replace.replace = true;
  EXPECT_EQ(TrackDatabase(replace, db_folder).sequences.size(), 2u);
  EXPECT_TRUE(Database::Open(db_folder).tracked());
  // --replace with --sequences replaces those only: the other sequence's poses stay as they are.
  auto walk_joints = [&] {
    const Database db = Database::Open(db_folder);
    const int walk = db.Sequences().front().id;
    std::vector<float> joints;
    for (int f = 0; f < db.FrameCount(walk); ++f) {
      const std::optional<JointArrayF> j = db.LoadFrameJoints(walk, f, PoseKind::kTracked);
      if (!j) return std::vector<float>{};
      for (const auto& p : *j) joints.insert(joints.end(), {p.x(), p.y(), p.z()});
    }
    return joints;
  };
  const std::vector<float> before = walk_joints();
  ASSERT_FALSE(before.empty());
  TrackDatabaseOptions replace_wave = replace;
  replace_wave.sequences = {"wave_dir000"};
  const TrackDatabaseSummary c = TrackDatabase(replace_wave, db_folder);
  ASSERT_EQ(c.sequences.size(), 1u);
  EXPECT_EQ(c.sequences[0].name, "wave_dir000");
  EXPECT_TRUE(c.database_tracked);
  EXPECT_EQ(walk_joints(), before);
  EXPECT_EQ(Database::Open(db_folder).TrackedSequences().size(), 2u);
  // vbc's own poses of both sequences as markers: --sequences picks the file's sequence by name.
  TrackDatabaseOptions by_markers = QuietWithTrueMarkers(db_folder);
  by_markers.tracker = quiet.tracker;
  by_markers.replace = true;
  by_markers.sequences = {"wave_dir000"};
  EXPECT_EQ(TrackDatabase(by_markers, db_folder).sequences.size(), 1u);
  EXPECT_EQ(walk_joints(), before);
  for (const TrackingErrorSummary::Sequence& s : TrackingErrors(db_folder).sequences) {
    if (s.name == "wave_dir000") EXPECT_LT(s.per_joint_mean_cm[static_cast<int>(CanonicalJoint::kLeftWrist)], 3.0);
  }
  // With another actor (another skeleton), replacing one sequence would mix two skeletons: refused
  // before anything is cleared.
  const fs::path other = testing::SharedDataDir() / "actors/mh-male-casual/actor.glb";
  if (fs::exists(other)) {
    TrackDatabaseOptions other_actor = replace_wave;
    other_actor.actor_file = other;
    const std::string message = testing::InputErrorMessage([&] { TrackDatabase(other_actor, db_folder); });
    EXPECT_NE(message.find("tracked with another actor"), std::string::npos) << message;
    EXPECT_EQ(walk_joints(), before);
    EXPECT_TRUE(Database::Open(db_folder).tracked());
  }
}

TEST_F(TrackDatabaseTest, APosedCaptureIsReplacedOnlyWithReplace) {
  const fs::path db_folder = Capture("posed", {"builtin:wave"}, /*untracked=*/false);
  const TrackDatabaseOptions quiet = QuietAndBrief();
  const std::string message = testing::InputErrorMessage([&] { TrackDatabase(quiet, db_folder); });
  EXPECT_NE(message.find("already has tracked poses"), std::string::npos) << message;
  EXPECT_NE(message.find("--replace"), std::string::npos) << message;
  TrackDatabaseOptions replace = quiet;
  replace.replace = true;
  // A capture's poses are replaced all together or not at all.
  TrackDatabaseOptions some = replace;
  some.sequences = {"wave_dir000"};
  const std::string partial = testing::InputErrorMessage([&] { TrackDatabase(some, db_folder); });
  EXPECT_NE(partial.find("come from its capture"), std::string::npos) << partial;
  EXPECT_TRUE(Database::Open(db_folder).tracked());
  EXPECT_EQ(TrackDatabase(replace, db_folder).sequences.size(), 1u);
}

TEST_F(TrackDatabaseTest, ADatabaseWithoutMasksIsAnErrorNotNonsense) {
  const fs::path db_folder = Capture("nomasks", {"builtin:wave"});
  OverwriteMasks(db_folder, -1, 255);  // every mask the whole image: no segmentation
  const std::string message = testing::InputErrorMessage([&] { TrackDatabase(Quiet(), db_folder); });
  EXPECT_NE(message.find("no frame can be tracked"), std::string::npos) << message;
  EXPECT_NE(message.find("wave_dir000"), std::string::npos) << message;
  EXPECT_FALSE(Database::Open(db_folder).tracked());
  // A missing mask file is named.
  const Database db = Database::Open(db_folder);
  const std::string mask = db.LoadFrameView(db.Sequences()[0].id, 1, 2).mask_ref;
  ASSERT_TRUE(fs::remove(db_folder / mask));
  const std::string missing = testing::InputErrorMessage([&] { TrackDatabase(Quiet(), db_folder); });
  EXPECT_NE(missing.find(fs::path(mask).filename().string()), std::string::npos) << missing;
}

TEST_F(TrackDatabaseTest, KeepsTheKeypointsOfThePersonOnTheMask) {
  const fs::path db_folder = Capture("people", {"builtin:wave"});
  const Database db = Database::Open(db_folder);
  const std::vector<Camera> cameras = db.Cameras();
  const FrameTracker tracker(TrackerOptions{}, *actor_, cameras);
  const int id = db.Sequences()[0].id;
  const Pose truth = db.LoadFramePose(id, 0, PoseKind::kTrue)->pose;
  const std::vector<Rigid3d> world = ForwardKinematics(actor_->skeleton, truth);
  TrackInputs inputs;
  std::vector<std::vector<TrackInputs::Person>> per_camera(cameras.size());
  for (size_t c = 0; c < cameras.size(); ++c) {
    TrackInputs::Person actor_person, bystander;
    for (int j = 0; j < kNumCanonicalJoints; ++j) {
      const int joint = actor_->canonical_joints[j];
      Vec2d p;
      ASSERT_TRUE(cameras[c].Project(world[joint].translation(), &p));
      actor_person.joints.push_back({static_cast<int>(c), true, joint, p, 0.7});
      bystander.joints.push_back({static_cast<int>(c), true, joint, p + Vec2d(70, 0), 0.95});  // more confident, off the mask
    }
    per_camera[c] = {bystander, actor_person};
  }
  inputs.keypoints[0] = per_camera;
  FrameObservation observation;
  for (int c = 0; c < db.NumCameras(); ++c) observation.masks.push_back(MakeMaskField(db.ReadMask(id, 0, c), 4));
  inputs.AddTo(tracker, 0, &observation);
  ASSERT_EQ(observation.keypoints.size(), cameras.size() * kNumCanonicalJoints);
  for (const PointTarget& k : observation.keypoints) EXPECT_DOUBLE_EQ(k.weight, 0.7);
}

TEST_F(TrackDatabaseTest, ATemplateWithoutCanonicalJointsIsRefused) {
  Actor broken = *actor_;
  broken.canonical_joints[static_cast<int>(CanonicalJoint::kLeftElbow)] = -1;
  const std::string message = testing::InputErrorMessage([&] { MakePoseParameterization(broken); });
  EXPECT_NE(message.find("left_elbow"), std::string::npos) << message;
}

}  // namespace
}  // namespace vbc
