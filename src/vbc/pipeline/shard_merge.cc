#include "vbc/pipeline/shard_merge.h"

#include "vbc/pipeline/main_light.h"

namespace vbc {

MergeSummary MergeDatabaseShards(MergeOptions options, const std::filesystem::path& database_folder) {
  options.finish_run = [](const ShardManifest& shard0, Database* db) {
    if (shard0.kind == ShardKind::kSegment) WriteMainLight(shard0.sequences, db);
  };
  return MergeShards(options, database_folder);
}

}  // namespace vbc
