// `vbc track --shard I/N` and `vbc db merge`: tracked in 2 shards and merged, a database holds the
// same tracked poses, retrieval data and per-frame tracking rows as one tracked in one process (the
// sequences' summaries differ only in their timing), and passes db verify; the merge refuses the
// shards once the database changed under them.
#include <gtest/gtest.h>

#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/database/catalog_content_test_util.h"
#include "vbc/database/db_info.h"
#include "vbc/database/db_merge.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/pipeline/track_database.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

TEST(TrackShard, MergedShardsEqualASingleProcessTracking) {
  if (!fs::exists(SampleActorOptions{}.mesh_file)) GTEST_SKIP() << "human.zae absent (install assimp-testmodels)";
  const Actor actor = BuildSampleActor(SampleActorOptions{}, nullptr);
  const fs::path captured = testing::CaptureSmallDatabase(actor, "track_shard", {"builtin:punch", "builtin:wave", "builtin:walk"},
                                                          /*untracked=*/true, 0.01, "1");
  const fs::path single = captured.parent_path() / "single", sharded = captured.parent_path() / "sharded";
  fs::copy(captured, single, fs::copy_options::recursive);
  fs::copy(captured, sharded, fs::copy_options::recursive);
  TrackDatabaseOptions o;
  o.quiet = true;
  o.tracker.outer_iterations = 1;
  o.tracker.solver_iterations = 4;
  o.tracker.flow_points_per_camera = 0;
  o.tracker.backward_pass = false;
  TrackDatabase(o, single);
  for (int i : {1, 0}) {
    TrackDatabaseOptions s = o;
    s.shard = {i, 2};
    TrackDatabase(s, sharded);
  }
  EXPECT_FALSE(Database::Open(sharded).tracked()) << "a shard wrote into the main catalog";

  // Shards of a database that changed since they ran (here: a segmentation recorded) are refused.
  const fs::path changed = captured.parent_path() / "changed";
  fs::copy(sharded, changed, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  Database::Open(changed, /*read_only=*/false).WriteSegmentation(1, Json::object());
  const std::string message = testing::InputErrorMessage([&] { MergeShards(MergeOptions{}, changed); });
  EXPECT_NE(message.find("not the database the shards ran on"), std::string::npos) << message;

  MergeShards(MergeOptions{}, sharded);
  const VerifyReport report = VerifyDatabase(sharded);
  EXPECT_TRUE(report.ok()) << report.ToText();
  EXPECT_TRUE(Database::Open(sharded).tracked());
  EXPECT_EQ(testing::DatabaseContent(single, {"tracking_sequences"}), testing::DatabaseContent(sharded, {"tracking_sequences"}));
  EXPECT_EQ(testing::UntimedRecords(Database::Open(single).TrackedSequences(), "/seconds_per_frame"),
            testing::UntimedRecords(Database::Open(sharded).TrackedSequences(), "/seconds_per_frame"));
}

}  // namespace
}  // namespace vbc
