// `vbc studio capture --shard I/N` and `vbc db merge`: a sharded capture merged equals a
// single-process capture (rows and file bytes); the merge refuses missing and incomplete shards,
// shards of another calibration or other settings, and two runs' shards side by side; a killed or
// removed shard run again merges to the same result.
#include <gtest/gtest.h>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/database/catalog_content_test_util.h"
#include "vbc/database/db_info.h"
#include "vbc/database/db_merge.h"
#include "vbc/database/sqlite.h"
#include "vbc/pipeline/capture.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// 3 cameras of 120x90 around the studio centre; `turn` turns the rig (another calibration).
fs::path WriteRig(const fs::path& dir, double turn = 0) {
  std::vector<Camera> cameras;
  for (int c = 0; c < 3; ++c) {
    const double a = 2 * M_PI * c / 3 + turn;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3.5 * std::sin(a), 1.3, 3.5 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 120, 90));
  }
  const fs::path path = dir / fmt::format("rig{}.json", turn);
  WriteCamerasJson(path, cameras);
  return path;
}

class CaptureShardTest : public testing::SampleActorTest {
 protected:
  void SetUp() override {
    SampleActorTest::SetUp();
    if (IsSkipped()) return;
    dir_ = testing::TempDir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // 6 sequences (walk, wave, punch, each in 2 directions) of 3 frames.
  CaptureOptions Options(double turn = 0) const {
    CaptureOptions o;
    o.rig = WriteRig(dir_, turn).string();
    o.motions = {"builtin:walk", "builtin:wave", "builtin:punch"};
    o.directions = 2;
    o.frames = "3";
    o.fps = 30;
    o.quiet = true;
    return o;
  }
  void CaptureShards(const fs::path& db, int count, std::vector<int> which = {}, double turn = 0) const {
    if (which.empty())
      for (int i = 0; i < count; ++i) which.push_back(i);
    for (int i : which) {
      CaptureOptions o = Options(turn);
      o.shard = {i, count};
      CaptureDatabase(o, *actor_, db);
    }
  }
  fs::path Single() const {
    const fs::path db = dir_ / "single";
    CaptureDatabase(Options(), *actor_, db);
    return db;
  }
  fs::path dir_;
};

TEST_F(CaptureShardTest, MergedShardsEqualASingleProcessCapture) {
  const fs::path single = Single();
  for (int count : {3, 4}) {
    const fs::path db = dir_ / fmt::format("sharded{}", count);
    CaptureShards(db, count);
    EXPECT_FALSE(fs::exists(db / kCatalogFileName)) << "a shard wrote into the main catalog";
    const MergeSummary summary = MergeShards(MergeOptions{}, db);
    EXPECT_EQ(summary.shards, count);
    EXPECT_EQ(summary.sequences, 6);
    EXPECT_FALSE(fs::exists(db / kShardsFolderName));
    const VerifyReport report = VerifyDatabase(db);
    EXPECT_TRUE(report.ok()) << report.ToText();
    EXPECT_EQ(testing::DatabaseContent(single), testing::DatabaseContent(db)) << count << " shards";
  }
}

TEST_F(CaptureShardTest, MergeRefusesAMissingOrIncompleteShard) {
  const fs::path db = dir_ / "db";
  CaptureShards(db, 3, {0, 2});
  std::string message = testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, db); });
  EXPECT_NE(message.find("capture-1-of-3"), std::string::npos) << message;
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
  CaptureShards(db, 3, {1});
  const fs::path manifest = db / "shards" / "capture-1-of-3" / "shard.json";
  Json j = ReadJsonFile(manifest);
  j["complete"] = false;
  WriteJsonFile(manifest, j);
  message = testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, db); });
  EXPECT_NE(message.find("incomplete"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(db / kCatalogFileName));
}

TEST_F(CaptureShardTest, MergeRefusesAShardOfAnotherCalibrationOrDatabase) {
  const fs::path db = dir_ / "db", other = dir_ / "other";
  CaptureShards(db, 3);
  CaptureShards(other, 3, {1}, /*turn=*/0.3);
  fs::remove_all(db / "shards" / "capture-1-of-3");
  fs::copy(other / "shards" / "capture-1-of-3", db / "shards" / "capture-1-of-3", fs::copy_options::recursive);
  const std::string message = testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, db); });
  EXPECT_NE(message.find("capture-1-of-3"), std::string::npos) << message;
  EXPECT_NE(message.find("another calibration"), std::string::npos) << message;

  // A shard of other settings (2 frames per sequence instead of 3) is refused too.
  fs::remove_all(db / "shards" / "capture-1-of-3");
  CaptureOptions fewer = Options();
  fewer.frames = "2";
  fewer.shard = {1, 3};
  CaptureDatabase(fewer, *actor_, db);
  const std::string settings = testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, db); });
  EXPECT_NE(settings.find("other settings"), std::string::npos) << settings;

  // A rerun of shard 1 into a folder holding another run's shard is refused too.
  EXPECT_NE(testing::InputErrorMessage([&] { CaptureShards(db, 3, {1}); }).find("another run"), std::string::npos);

  // Shards of 3 and of 4 side by side: one run at a time.
  fs::remove_all(db / "shards" / "capture-1-of-3");
  CaptureShards(db, 3, {1});
  CaptureShards(db, 4, {0});
  EXPECT_NE(testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, db); }).find("several runs"), std::string::npos);
}

TEST_F(CaptureShardTest, AKilledOrRemovedShardRunAgainMergesToTheSameResult) {
  const fs::path single = Single();
  const fs::path db = dir_ / "db";
  CaptureShards(db, 3);
  // Shard 1 as a kill leaves it: its last frames not written, shard.json not complete.
  const fs::path shard1 = db / "shards" / "capture-1-of-3";
  {
    SqliteConnection sql((shard1 / kCatalogFileName).string(), false);
    sql.Exec("DELETE FROM frame_views WHERE frame_index = 2; DELETE FROM frames WHERE frame_index = 2; "
             "DELETE FROM true_poses WHERE frame_index = 2; UPDATE sequences SET complete = 0");
  }
  Json j = ReadJsonFile(shard1 / "shard.json");
  j["complete"] = false;
  WriteJsonFile(shard1 / "shard.json", j);
  CaptureShards(db, 3, {1});  // resumes
  // Shard 2 removed and run again from scratch.
  fs::remove_all(db / "shards" / "capture-2-of-3");
  CaptureShards(db, 3, {2});
  MergeShards(MergeOptions{}, db);
  EXPECT_TRUE(VerifyDatabase(db).ok());
  EXPECT_EQ(testing::DatabaseContent(single), testing::DatabaseContent(db));
}

}  // namespace
}  // namespace vbc
