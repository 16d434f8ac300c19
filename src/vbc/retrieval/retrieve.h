// `vbc retrieve`: database + query -> plan.json (and optionally the timeline picture).
#pragma once

#include <filesystem>
#include <string>

#include "vbc/body/actor.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/retrieval/plan.h"
#include "vbc/retrieval/retrieval.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct RetrieveCommandOptions {
  std::filesystem::path database;  // folder with catalog.sqlite
  std::filesystem::path query;     // query.json
  std::filesystem::path actor;     // empty = the database's actor.glb
  std::filesystem::path output;    // plan.json
  std::filesystem::path timeline;  // optional .png of the timeline
  RetrievalOptions retrieval;
  int threads = 0;                 // 0 = all cores
  bool quiet = false;
};

// The actor a database was captured with: `override_file` when given, else DB/actor.glb. Checks
// that its skeleton and facet count are the database's (InputError naming both otherwise).
Actor LoadDatabaseActor(const Database& database, const std::filesystem::path& override_file);
// The checks LoadDatabaseActor makes of an actor loaded from `file`.
void CheckDatabaseActor(const Database& database, const Actor& actor, const std::filesystem::path& file);

// What a retrieval reads, loaded: the database (tracked), its actor and the query, with the files
// the plan names (absolute paths are written).
struct RetrievalInputs {
  const Database* database = nullptr;
  const Actor* actor = nullptr;
  std::filesystem::path actor_file;
  const Query* query = nullptr;
  std::filesystem::path query_file;  // relative camera-path files in the query resolve against its folder
};

// Runs retrieval and returns the plan (nothing is written). InputError when the database
// has no tracked poses or the query selects no frames. `threads` is recorded in the plan.
Plan RetrievePlan(const RetrievalOptions& options, const RetrievalInputs& inputs, int threads = 0);

// Runs retrieval and writes the plan (and the timeline when asked) atomically. Returns the plan.
Plan RunRetrieve(const RetrieveCommandOptions& options);

}  // namespace vbc
