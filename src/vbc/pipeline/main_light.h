// The main light `vbc db segment` estimates from the shadows the tracked actor casts
// (shadow_light.h), over all the sequences of a run: each sequence's segmentation record keeps its
// time steps' votes ("shadow_votes"), and once every sequence is segmented the estimate over all
// their votes is written into each record ("main_light", which `vbc synth` reads). A sharded run
// writes it when `vbc db merge` folds the shards in (shard_merge.h), so it does not depend on the
// split.
#pragma once

#include <string>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

class Database;

inline constexpr const char* kShadowVotesKey = "shadow_votes";
inline constexpr const char* kMainLightKey = "main_light";

// Estimates the main light from the votes in the segmentation records of `sequences` (names) and
// writes it into each of those records that has votes; returns the estimate (shadow_light.h's
// summary: direction, time_steps, spread_deg, floor_y), or an empty object when no record has votes
// (segmented without the tracked mesh). InputError naming the record when its votes are malformed.
Json WriteMainLight(const std::vector<std::string>& sequences, Database* db);

}  // namespace vbc
