#include "vbc/pipeline/capture.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/database/sqlite.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// A small, fast rig: 3 cameras at 160x120 around the studio centre.
fs::path WriteTinyRig(const fs::path& dir) {
  std::vector<Camera> cameras;
  for (int c = 0; c < 3; ++c) {
    const double a = 2 * M_PI * c / 3;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3.5 * std::sin(a), 1.3, 3.5 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 160, 120));
  }
  const fs::path path = dir / "tiny_rig.json";
  WriteCamerasJson(path, cameras);
  return path;
}

class CaptureTest : public testing::SampleActorTest {
 protected:
  CaptureOptions TinyOptions(const fs::path& dir) const {
    CaptureOptions o;
    o.rig = WriteTinyRig(dir).string();
    o.motions = {"builtin:walk", "builtin:wave"};
    o.directions = 2;
    o.frames = "4";
    o.fps = 30;
    o.quiet = true;
    return o;
  }
};

TEST_F(CaptureTest, ExactPosesGiveMasksMatchingTheStoredPose) {
  const fs::path dir = testing::TempDir("capture_exact");
  fs::remove_all(dir / "db");
  CaptureOptions o = TinyOptions(dir);
  o.noise.mean_joint_error_m = 0;
  const CaptureSummary s = CaptureDatabase(o, *actor_, dir / "db");
  EXPECT_EQ(s.sequences, 4);
  EXPECT_EQ(s.frames_written, 16);
  const Database db = Database::Open(dir / "db", true);
  for (const SequenceInfo& seq : db.Sequences()) {
    for (int f : db.CompletedFrames(seq.id)) {
      const FramePose tracked = *db.LoadFramePose(seq.id, f, PoseKind::kTracked);
      std::vector<Vec3f> positions;
      SkinMesh(actor_->mesh.positions, {}, actor_->weights, SkinningTransforms(actor_->skeleton, tracked.pose), &positions, nullptr);
      for (int c = 0; c < db.NumCameras(); ++c) {
        const cv::Mat mask = db.ReadMask(seq.id, f, c);
        RasterOptions ro;
        ro.supersample = 2;
        RasterBuffers b;
        Rasterize(ro, db.Cameras()[c], positions, actor_->mesh.faces, {}, &b);
        int64_t inter = 0, uni = 0;
        for (int y = 0; y < mask.rows; ++y) {
          for (int x = 0; x < mask.cols; ++x) {
            const bool m = mask.at<uint8_t>(y, x) > 127;
            const bool r = b.coverage[b.Index(x, y)] >= 128;
            inter += m && r;
            uni += m || r;
          }
        }
        ASSERT_GT(uni, 0);
        EXPECT_GE(static_cast<double>(inter) / uni, 0.99) << seq.name << " frame " << f << " camera " << c;
      }
    }
  }
  EXPECT_TRUE(VerifyDatabase(dir / "db").ok()) << VerifyDatabase(dir / "db").ToText();
}

TEST_F(CaptureTest, DefaultNoiseHasTheConfiguredMeanJointError) {
  const fs::path dir = testing::TempDir("capture_noise");
  fs::remove_all(dir / "db");
  CaptureOptions o = TinyOptions(dir);
  o.frames = "30";
  o.motions = {"builtin:walk"};
  o.directions = 1;
  // Only poses matter here: a 1-camera rig keeps it quick.
  const CaptureSummary s = CaptureDatabase(o, *actor_, dir / "db");
  EXPECT_NEAR(s.mean_tracking_error_m, o.noise.mean_joint_error_m, 0.05 * o.noise.mean_joint_error_m);
  const Database db = Database::Open(dir / "db", true);
  const SequenceInfo seq = db.Sequences()[0];
  double sum = 0;
  int n = 0;
  for (int f : db.CompletedFrames(seq.id)) {
    const FramePose t = *db.LoadFramePose(seq.id, f, PoseKind::kTracked);
    const FramePose g = *db.LoadFramePose(seq.id, f, PoseKind::kTrue);
    for (int c = 0; c < kNumCanonicalJoints; ++c) {
      sum += (t.joints_in_world[c] - g.joints_in_world[c]).norm();
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, o.noise.mean_joint_error_m, 0.05 * o.noise.mean_joint_error_m);
}

TEST_F(CaptureTest, RerunSkipsStoredFramesAndAddsNothing) {
  const fs::path dir = testing::TempDir("capture_rerun");
  fs::remove_all(dir / "db");
  const CaptureOptions o = TinyOptions(dir);
  CaptureDatabase(o, *actor_, dir / "db");
  const CaptureSummary again = CaptureDatabase(o, *actor_, dir / "db");
  EXPECT_EQ(again.frames_written, 0);
  EXPECT_EQ(again.frames_skipped, 16);
  const Database db = Database::Open(dir / "db", true);
  EXPECT_EQ(db.TotalFrameCount(), 16);
  EXPECT_EQ(db.TotalFrameViewCount(), 48);
}

// Resuming a capture into a database filmed with another actor (the same mesh) mixed the two, and
// a different --format was ignored (issue 26): the catalog records actor.glb's SHA-256 and the
// storage, and a resume that differs is refused naming both.
TEST_F(CaptureTest, ResumeRefusesAnotherActorOrStorage) {
  const fs::path dir = testing::TempDir("capture_resume_mismatch");
  fs::remove_all(dir / "db");
  CaptureOptions o = TinyOptions(dir);
  o.motions = {"builtin:walk"};
  o.directions = 1;
  o.frames = "2";
  CaptureDatabase(o, *actor_, dir / "db");
  EXPECT_EQ(Database::Open(dir / "db").actor_digest(), FileSha256Hex(dir / "db" / kDatabaseActorFileName));
  EXPECT_TRUE(VerifyDatabase(dir / "db").ok());

  Actor other = *actor_;
  other.name = "another_actor";
  std::string message = testing::InputErrorMessage([&] { CaptureDatabase(o, other, dir / "db"); });
  EXPECT_NE(message.find("another actor than 'another_actor'"), std::string::npos) << message;
  CaptureOptions jpeg = o;
  jpeg.images.format = ImageFormat::kJpeg;
  message = testing::InputErrorMessage([&] { CaptureDatabase(jpeg, *actor_, dir / "db"); });
  EXPECT_NE(message.find("stores its images as png, this run asks for --format jpeg"), std::string::npos) << message;
  EXPECT_EQ(CaptureDatabase(o, *actor_, dir / "db").frames_written, 0);

  // A database made before the digest was recorded: actor.glb stands for it, and is recorded.
  {
    SqliteConnection sql((dir / "db" / kCatalogFileName).string(), false);
    sql.Exec("DELETE FROM meta WHERE key = 'actor_digest'");
  }
  EXPECT_EQ(Database::Open(dir / "db").actor_digest(), "");
  message = testing::InputErrorMessage([&] { CaptureDatabase(o, other, dir / "db"); });
  EXPECT_NE(message.find("another actor"), std::string::npos) << message;
  EXPECT_EQ(CaptureDatabase(o, *actor_, dir / "db").frames_written, 0);
  EXPECT_EQ(Database::Open(dir / "db").actor_digest(), FileSha256Hex(dir / "db" / kDatabaseActorFileName));
}

TEST_F(CaptureTest, BadInputs) {
  const fs::path dir = testing::TempDir("capture_bad");
  CaptureOptions o = TinyOptions(dir);
  o.motions = {"builtin:moonwalk"};
  EXPECT_THROW(CaptureDatabase(o, *actor_, dir / "db1"), InputError);
  // A rig looking away from the actor.
  std::vector<Camera> away = {LookAtCamera("away", Vec3d(0, 1.3, 3.5), Vec3d(0, 1.3, 7), Vec3d::UnitY(), 45, 160, 120)};
  WriteCamerasJson(dir / "away.json", away);
  o = TinyOptions(dir);
  o.rig = (dir / "away.json").string();
  try {
    CaptureDatabase(o, *actor_, dir / "db2");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("away"), std::string::npos) << e.what();
  }
  // An image size is for preset rigs; a calibration keeps its own.
  o = TinyOptions(dir);
  o.width = 320;
  o.height = 240;
  EXPECT_THROW(CaptureDatabase(o, *actor_, dir / "db3"), InputError);
  o.rig = "small8";
  o.height = 0;
  EXPECT_THROW(CaptureDatabase(o, *actor_, dir / "db4"), InputError);
}

TEST_F(CaptureTest, PresetRigAtAnotherImageSize) {
  const fs::path dir = testing::TempDir("capture_size");
  fs::remove_all(dir / "db");
  CaptureOptions o = TinyOptions(dir);
  o.rig = "paper12";
  o.motions = {"builtin:wave"};
  o.directions = 1;
  o.frames = "1";
  o.width = 324;
  o.height = 243;
  CaptureDatabase(o, *actor_, dir / "db");
  const Database db = Database::Open(dir / "db", true);
  ASSERT_EQ(db.Cameras().size(), 12u);
  for (const Camera& c : db.Cameras()) {
    EXPECT_EQ(c.width, 324);
    EXPECT_EQ(c.height, 243);
  }
  // Resuming the same folder at the preset's own size is another rig.
  o.width = o.height = 0;
  EXPECT_THROW(CaptureDatabase(o, *actor_, dir / "db"), InputError);
}

}  // namespace
}  // namespace vbc
