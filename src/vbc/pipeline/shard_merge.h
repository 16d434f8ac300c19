// `vbc db merge DB` of any run (db_merge.h): capture, track and segment shards. A segment run's
// main light is estimated over the votes of all its sequences inside the merge's transaction
// (main_light.h), so the merged records equal a single-process segmentation's.
#pragma once

#include <filesystem>

#include "vbc/database/db_merge.h"

namespace vbc {

MergeSummary MergeDatabaseShards(MergeOptions options, const std::filesystem::path& database_folder);

}  // namespace vbc
