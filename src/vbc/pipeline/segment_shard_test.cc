// `vbc db segment --shard I/N` and `vbc db merge`: a tracked capture without plates (so the plates
// are a temporal median over all the run's sequences, and the tracked mesh is the prior, with the
// main light from its shadows), segmented in 2 shards and merged, holds the same masks (bytes),
// rows and segmentation records (but their timing) as one segmented in one process, and passes
// db verify; a shard stopped midway resumes after its finished sequence; the merge refuses an
// incomplete shard and a shard of other settings, and a shard never writes into the database.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/database/catalog_content_test_util.h"
#include "vbc/database/db_info.h"
#include "vbc/database/sqlite.h"
#include "vbc/pipeline/main_light.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/pipeline/segment_database.h"
#include "vbc/pipeline/shard_merge.h"
#include "vbc/util/json_io.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// Each segmentation record without its timing.
std::vector<Json> UntimedRecords(const fs::path& folder) {
  return testing::UntimedRecords(Database::Open(folder).Segmentations(), "/summary/seconds");
}

// The database's content but its staging area.
std::map<std::string, std::vector<std::string>> ContentButShards(const fs::path& folder) {
  auto content = testing::DatabaseContent(folder);
  std::erase_if(content["files"], [](const std::string& f) { return f.starts_with("shards/"); });
  return content;
}

SegmentDatabaseSummary SegmentShardOf(SegmentDatabaseOptions o, int index, int count, const fs::path& db) {
  o.shard = {index, count};
  return SegmentDatabase(o, db);
}

void MarkIncomplete(const fs::path& shard) {
  Json j = ReadJsonFile(shard / "shard.json");
  j["complete"] = false;
  WriteJsonFile(shard / "shard.json", j);
}

TEST(SegmentShard, MergedShardsEqualASingleProcessSegmentation) {
  if (!fs::exists(SampleActorOptions{}.mesh_file)) GTEST_SKIP() << "human.zae absent (install assimp-testmodels)";
  const Actor actor = BuildSampleActor(SampleActorOptions{}, nullptr);
  const fs::path captured = testing::CaptureSmallDatabase(actor, "segment_shard", {"builtin:punch", "builtin:wave", "builtin:walk"},
                                                          /*untracked=*/false);
  fs::remove_all(captured / "plates");  // the plates are then the median over all the sequences
  {
    // Records of an earlier segmentation, which the shards must not take for their own.
    Database db = Database::Open(captured, /*read_only=*/false);
    for (const SequenceInfo& s : db.Sequences()) db.WriteSegmentation(s.id, {{"plates", "earlier"}});
  }
  const fs::path dir = captured.parent_path();
  const fs::path single = dir / "single", sharded = dir / "sharded", foreign = dir / "foreign";
  for (const fs::path& to : {single, sharded, foreign}) fs::copy(captured, to, fs::copy_options::recursive);
  SegmentDatabaseOptions o;
  o.quiet = true;
  const SegmentDatabaseSummary whole = SegmentDatabase(o, single);
  ASSERT_EQ(whole.plates, "median");
  ASSERT_EQ(whole.sequences.size(), 3u);
  EXPECT_EQ(whole.sequences[0].prior, "mesh");

  // Shard 0 does sequences 0 and 2, shard 1 sequence 1; the database is left as it was.
  const auto before = ContentButShards(sharded);
  EXPECT_EQ(SegmentShardOf(o, 1, 2, sharded).sequences.size(), 1u);
  const SegmentDatabaseSummary shard0 = SegmentShardOf(o, 0, 2, sharded);
  EXPECT_EQ(shard0.sequences.size(), 2u);
  EXPECT_EQ(shard0.plates, "median");
  EXPECT_TRUE(ContentButShards(sharded) == before) << "a shard wrote into the database";

  // Shard 0 as a kill during its second sequence leaves it: that sequence's record not written,
  // one of its masks already replaced, shard.json not complete. The merge refuses it; a rerun
  // segments only that sequence again.
  const fs::path staged0 = sharded / "shards" / "segment-0-of-2";
  {
    SqliteConnection sql((staged0 / kCatalogFileName).string(), /*read_only=*/false);
    sql.Exec("DELETE FROM segmentation_sequences WHERE sequence_id = (SELECT sequence_id FROM sequences WHERE name = 'walk_dir000')");
  }
  const fs::path mask = staged0 / "masks" / "walk_dir000" / "c0" / "000001.png";
  ASSERT_TRUE(fs::is_regular_file(fs::symlink_status(mask))) << mask;
  ASSERT_TRUE(cv::imwrite(mask.string(), cv::Mat(180, 240, CV_8UC1, cv::Scalar(255))));
  MarkIncomplete(staged0);
  std::string message = testing::InputErrorMessage([&] { MergeDatabaseShards(MergeOptions{}, sharded); });
  EXPECT_NE(message.find("segment-0-of-2"), std::string::npos) << message;
  EXPECT_NE(message.find("incomplete"), std::string::npos) << message;
  const SegmentDatabaseSummary resumed = SegmentShardOf(o, 0, 2, sharded);
  EXPECT_EQ(resumed.already_segmented, 1);
  ASSERT_EQ(resumed.sequences.size(), 1u);
  EXPECT_EQ(resumed.sequences[0].name, "walk_dir000");

  // A shard of another run (another threshold) beside them is refused, naming it.
  SegmentDatabaseOptions other = o;
  other.segmentation.subtraction.threshold_sigmas = 6;
  SegmentShardOf(other, 1, 2, foreign);
  const fs::path staged1 = sharded / "shards" / "segment-1-of-2", kept = sharded / "kept";
  fs::rename(staged1, kept);
  fs::rename(foreign / "shards" / "segment-1-of-2", staged1);
  message = testing::InputErrorMessage([&] { MergeDatabaseShards(MergeOptions{}, sharded); });
  EXPECT_NE(message.find("segment-1-of-2"), std::string::npos) << message;
  EXPECT_NE(message.find("other settings"), std::string::npos) << message;
  // ... and so is a rerun of shard 1 with the first settings into that folder.
  EXPECT_NE(testing::InputErrorMessage([&] { SegmentShardOf(o, 1, 2, sharded); }).find("another run"), std::string::npos);
  fs::remove_all(staged1);
  fs::rename(kept, staged1);

  const MergeSummary merged = MergeDatabaseShards(MergeOptions{}, sharded);
  EXPECT_EQ(merged.kind, "segment");
  EXPECT_EQ(merged.sequences, 3);
  const VerifyReport report = VerifyDatabase(sharded);
  EXPECT_TRUE(report.ok()) << report.ToText();
  EXPECT_TRUE(testing::DatabaseContent(single, {"segmentation_sequences"}) ==
              testing::DatabaseContent(sharded, {"segmentation_sequences"}))
      << "the merged masks or rows differ from the single process's";
  const std::vector<Json> records = UntimedRecords(sharded);
  EXPECT_EQ(UntimedRecords(single), records);
  ASSERT_EQ(records.size(), 3u);
  for (const Json& r : records) {
    EXPECT_EQ(r[1][kShadowVotesKey].size(), 3u) << r.dump();  // one vote per frame
    EXPECT_EQ(r[1][kMainLightKey], whole.main_light) << r.dump();
  }
}

}  // namespace
}  // namespace vbc
