// The plan of a retrieval run (retrieval.h's RetrievalPlan with the database's names and the
// scores synthesis and the viewers show), ready for WritePlan (plan_io.h).
#pragma once

#include <filesystem>
#include <vector>

#include "vbc/retrieval/plan.h"
#include "vbc/retrieval/retrieval.h"

namespace vbc {

// What a run knows beside the plan: the files it read and its timings.
struct PlanContext {
  std::filesystem::path database, query, actor;
  bool camera_path_held = false;
  int threads = 0;
  Json stage_ms = Json::object();  // stage -> milliseconds
  double ms_per_frame = 0;
};

Plan MakePlan(const RetrievalOptions& options, const RetrievalDatabase& db, const QueryFeatures& query,
              const std::vector<std::vector<Candidate>>& candidates, const RetrievalPlan& plan,
              const PlanContext& context);

}  // namespace vbc
