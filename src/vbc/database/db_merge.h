// `vbc db merge DB` (DESIGN.md §9, issue 27): folds the shards of one run (shard.h: DB/shards/
// <kind>-I-of-N, all N of them, each complete) into DB's catalog in one transaction, and removes
// them. Refused, naming the shard and the problem, when a shard is missing or incomplete, or when
// the shards disagree on (or DB differs in) the database, calibration, actor, settings or N.
// Sequences are folded in the run's order, so the catalog's content (rows, ids, files) equals a
// single-process run's. An interrupted merge leaves the catalog as it was (the files already
// linked in are the same bytes a successful merge links) and the shards in place: rerun it.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "vbc/database/shard.h"
#include "vbc/util/json_io.h"

namespace vbc {

// The shard folders of one run found under DB/shards, by index.
struct ShardRun {
  ShardKind kind = ShardKind::kCapture;
  int count = 0;
  std::map<int, std::filesystem::path> folders;
  std::string Name() const;  // "capture of 4"
};

// Every run with shard folders under DB/shards (none when there is no such folder), by kind and N.
std::vector<ShardRun> FindShardRuns(const std::filesystem::path& database_folder);

class Database;

struct MergeOptions {
  bool keep_shards = false;  // leave the staging folders in place after the merge
  // Runs inside the merge's transaction once every sequence's rows are folded, given shard 0's
  // manifest (the run's kind and sequences): what a run computes over all its sequences and no
  // shard can alone (vbc db segment's main light; the pipeline's MergeDatabaseShards sets it).
  // Required to merge a segment run.
  std::function<void(const ShardManifest& shard0, Database* db)> finish_run;
};

struct MergeSummary {
  std::string kind;
  int shards = 0;
  int sequences = 0;  // folded into the catalog
  double seconds = 0;
  std::string ToText() const;
  Json ToJson() const;
};

MergeSummary MergeShards(const MergeOptions& options, const std::filesystem::path& database_folder);

}  // namespace vbc
