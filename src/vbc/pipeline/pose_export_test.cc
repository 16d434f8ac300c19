#include "vbc/pipeline/pose_export.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/motion/motion_import.h"
#include "vbc/pipeline/capture.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// A tiny rig: one camera at 96x72.
fs::path WriteTinyRig(const fs::path& dir) {
  const fs::path path = dir / "tiny_rig.json";
  WriteCamerasJson(path, {LookAtCamera("c0", Vec3d(0, 1.3, 3.5), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 96, 72)});
  return path;
}

// Captures, once: "one" = builtin:wave, 3 frames, one direction; "two" = builtin:walk and
// builtin:wave, 2 frames each. Both with tracking noise, so tracked and true poses differ.
class PoseExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (testing::SampleActorOrNull() == nullptr) return;
    const Actor& actor = *testing::SampleActorOrNull();
    dir_ = new fs::path(testing::TempDir("pose_export"));
    fs::remove_all(*dir_ / "one");
    fs::remove_all(*dir_ / "two");
    CaptureOptions o;
    o.rig = WriteTinyRig(*dir_).string();
    o.motions = {"builtin:wave"};
    o.directions = 1;
    o.frames = "3";
    o.fps = 30;
    o.quiet = true;
    CaptureDatabase(o, actor, *dir_ / "one");
    o.motions = {"builtin:walk", "builtin:wave"};
    o.frames = "2";
    CaptureDatabase(o, actor, *dir_ / "two");
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override {
    if (dir_ == nullptr) GTEST_SKIP() << "human.zae absent (install assimp-testmodels)";
  }
  static fs::path* dir_;
};
fs::path* PoseExportTest::dir_ = nullptr;

TEST_F(PoseExportTest, JsonHoldsTheStoredCanonicalJoints) {
  for (PoseKind which : {PoseKind::kTracked, PoseKind::kTrue}) {
    const fs::path out = *dir_ / (std::string("two_") + PoseKindName(which) + ".json");
    PoseExportOptions o;
    o.which = which;
    const PoseExportSummary s = ExportDatabasePoses(o, *dir_ / "two", out);
    EXPECT_EQ(s.sequences, 2);
    EXPECT_EQ(s.frames, 4);
    const Json j = ReadJsonFile(out);
    EXPECT_EQ(j["which"], PoseKindName(which));
    ASSERT_EQ(j["canonical_joint_names"].size(), 16u);
    EXPECT_EQ(j["canonical_joint_names"][0], "pelvis");
    EXPECT_EQ(j["canonical_joint_names"][15], "right_ankle");
    const Database db = Database::Open(*dir_ / "two", true);
    ASSERT_EQ(j["sequences"].size(), 2u);
    for (const Json& sj : j["sequences"]) {
      const int id = *db.FindSequence(sj["name"].get<std::string>());
      EXPECT_EQ(sj["fps"].get<double>(), 30);
      ASSERT_EQ(sj["frames"].size(), 2u);
      for (const Json& fj : sj["frames"]) {
        const FramePose pose = *db.LoadFramePose(id, fj["frame"].get<int>(), which);
        ASSERT_EQ(fj["canonical_joints"].size(), 16u);
        for (int c = 0; c < kNumCanonicalJoints; ++c) {
          for (int a = 0; a < 3; ++a) EXPECT_EQ(fj["canonical_joints"][c][a].get<float>(), pose.joints_in_world[c][a]);
        }
      }
    }
  }
  // One sequence by name.
  PoseExportOptions o;
  o.sequence = Database::Open(*dir_ / "two", true).Sequences()[1].name;
  EXPECT_EQ(ExportDatabasePoses(o, *dir_ / "two", *dir_ / "one_seq.json").sequences, 1);
  EXPECT_EQ(ReadJsonFile(*dir_ / "one_seq.json")["sequences"][0]["name"], o.sequence);
}

TEST_F(PoseExportTest, BvhReimportsToTheStoredJoints) {
  const Database db = Database::Open(*dir_ / "one", true);
  const SequenceInfo seq = db.Sequences().at(0);
  const Actor actor = LoadActor(*dir_ / "one" / kDatabaseActorFileName);
  for (PoseKind which : {PoseKind::kTracked, PoseKind::kTrue}) {
    const fs::path out = *dir_ / (std::string("one_") + PoseKindName(which) + ".bvh");
    PoseExportOptions o;
    o.which = which;
    const PoseExportSummary s = ExportDatabasePoses(o, *dir_ / "one", out);
    EXPECT_EQ(s.format, "bvh");
    EXPECT_EQ(s.frames, 3);
    const Motion m = ImportMotion(MotionImportOptions{}, out);
    ASSERT_EQ(m.num_frames(), 3);
    EXPECT_NEAR(m.fps, 30, 1e-6);
    ASSERT_EQ(m.skeleton.joint_names, actor.skeleton.joint_names);
    double max_error = 0;
    for (int f = 0; f < 3; ++f) {
      const FramePose pose = *db.LoadFramePose(seq.id, f, which);
      const std::vector<Vec3d> joints = JointPositionsAtFrame(m, f);
      for (int c = 0; c < kNumCanonicalJoints; ++c) {
        max_error = std::max(max_error, (joints[actor.canonical_joints[c]] - pose.joints_in_world[c].cast<double>()).norm());
      }
    }
    EXPECT_LT(max_error, 1e-3) << PoseKindName(which);
  }
}

TEST_F(PoseExportTest, ErrorsNameTheProblem) {
  PoseExportOptions o;
  // Several sequences without --sequence.
  std::string e = testing::InputErrorMessage([&] { ExportDatabasePoses(o, *dir_ / "two", *dir_ / "x.bvh"); });
  EXPECT_NE(e.find("pass --sequence"), std::string::npos) << e;
  const Database db = Database::Open(*dir_ / "two", true);
  EXPECT_NE(e.find(db.Sequences()[0].name), std::string::npos) << e;
  // Unknown sequence.
  o.sequence = "nope";
  e = testing::InputErrorMessage([&] { ExportDatabasePoses(o, *dir_ / "two", *dir_ / "x.json"); });
  EXPECT_NE(e.find("sequence 'nope'"), std::string::npos) << e;
  EXPECT_NE(e.find(db.Sequences()[1].name), std::string::npos) << e;
  // Bad extension.
  o.sequence = "";
  e = testing::InputErrorMessage([&] { ExportDatabasePoses(o, *dir_ / "two", *dir_ / "x.csv"); });
  EXPECT_NE(e.find("expected .json or .bvh"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(*dir_ / "x.csv"));
  // A skeleton that is not the database's.
  {
    Actor other = LoadActor(*dir_ / "one" / kDatabaseActorFileName);
    other.skeleton.joint_names.pop_back();
    other.skeleton.parents.pop_back();
    other.skeleton.rest_offsets.pop_back();
    other.skeleton.rest_rotations.pop_back();
    const Database one = Database::Open(*dir_ / "one", true);
    e = testing::InputErrorMessage([&] { SequencePosesMotion(one, PoseKind::kTracked, one.Sequences()[0].id, other.skeleton); });
    EXPECT_NE(e.find("joint rotations but the actor's skeleton has"), std::string::npos) << e;
  }
  EXPECT_EQ(PoseKindFromName("true"), PoseKind::kTrue);
  EXPECT_NE(testing::InputErrorMessage([] { PoseKindFromName("best"); }).find("tracked or true"), std::string::npos);
}

TEST(PoseExport, UntrackedDatabaseHasNoTrackedPoses) {
  const fs::path dir = testing::TempDir("pose_export_untracked");
  fs::remove_all(dir / "db");
  DatabaseCreateOptions create;
  create.cameras = {LookAtCamera("c0", Vec3d(0, 1.3, 3.5), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 32, 24)};
  create.tracked = false;
  {
    Database db = Database::Create(dir / "db", create);
    SequenceInfo info;
    info.name = "import";
    info.motion_source = "import:test";
    info.num_frames = 1;
    info.fps = 25;
    const int seq = db.FindOrAddSequence(info);
    FrameInput frame;
    frame.frame = 0;
    frame.views.push_back({cv::Mat(24, 32, CV_8UC3, cv::Scalar(1, 2, 3)), cv::Mat(24, 32, CV_8UC1, cv::Scalar(255)), {}, {}});
    db.WriteFrame(seq, frame);
  }
  for (PoseKind which : {PoseKind::kTracked, PoseKind::kTrue}) {
    PoseExportOptions o;
    o.which = which;
    const std::string e = testing::InputErrorMessage([&] { ExportDatabasePoses(o, dir / "db", dir / "poses.json"); });
    EXPECT_NE(e.find(std::string("database has no ") + PoseKindName(which) + " poses"), std::string::npos) << e;
    EXPECT_NE(e.find("sequence 'import'"), std::string::npos) << e;
  }
  EXPECT_FALSE(fs::exists(dir / "poses.json"));
}

}  // namespace
}  // namespace vbc
