#include "vbc/retrieval/retrieve.h"

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/catalog.h"
#include "vbc/query/query.h"
#include "vbc/retrieval/make_plan.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/plan_view.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

void RequireTracked(const Database& database) {
  if (!database.tracked())
    throw InputError(database.folder().string(), "",
                     "the database has no tracked poses (an untracked import); retrieval needs the "
                     "tracked skeleton of every frame");
}

}  // namespace

Actor LoadDatabaseActor(const Database& database, const fs::path& override_file) {
  const fs::path file = override_file.empty() ? database.folder() / kDatabaseActorFileName : override_file;
  if (!fs::exists(file)) {
    throw InputError(database.folder().string(), "",
                     fmt::format("no {} (databases captured before it was stored); pass the actor "
                                 "it was captured with, --actor FILE",
                                 kDatabaseActorFileName));
  }
  Actor actor = LoadActor(file);
  CheckDatabaseActor(database, actor, file);
  return actor;
}

void CheckDatabaseActor(const Database& database, const Actor& actor, const fs::path& file) {
  if (actor.skeleton.joint_names != database.skeleton_joint_names())
    throw InputError(file.string(), "",
                     fmt::format("skeleton ({} joints) differs from the database's ({} joints, actor "
                                 "'{}'): use the actor the database was captured with",
                                 actor.skeleton.joint_names.size(),
                                 database.skeleton_joint_names().size(), database.actor_name()));
  if (actor.mesh.num_faces() != database.num_facets())
    throw InputError(file.string(), "",
                     fmt::format("mesh has {} facets, the database's visibility {}: use the actor "
                                 "the database was captured with",
                                 actor.mesh.num_faces(), database.num_facets()));
}

Plan RetrievePlan(const RetrievalOptions& options, const RetrievalInputs& inputs, int threads) {
  options.Check();
  const Database& database = *inputs.database;
  const Actor& actor = *inputs.actor;
  Json stage_ms = Json::object();
  Timer total;

  Timer timer;
  RequireTracked(database);
  const RetrievalDatabase db = LoadRetrievalDatabase(options, database, actor.face_faces);
  stage_ms["load_database"] = timer.ElapsedMs();

  timer.Restart();
  const QueryEvaluation evaluation =
      EvaluateQuery(*inputs.query, actor, fs::absolute(inputs.query_file).parent_path());
  if (evaluation.frames.empty())
    throw InputError(inputs.query_file.string(), "", "the query selects no frames");
  if (evaluation.camera_path_held)
    VBC_LOG_WARN("{}: the camera path ends before the motion; its last camera is held",
                 inputs.query_file.string());
  std::vector<QueryTarget> targets;
  for (const QueryFrame& f : evaluation.frames) targets.push_back({f.pose, f.camera});
  const QueryFeatures features = PrepareQueryFeatures(options, actor, targets);
  stage_ms["prepare_query"] = timer.ElapsedMs();

  timer.Restart();
  const auto candidates = FindCandidates(options, db, features);
  stage_ms["candidates"] = timer.ElapsedMs();
  timer.Restart();
  const RetrievalPlan plan = MatchSequences(options, db, features, candidates);
  stage_ms["matching"] = timer.ElapsedMs();
  const int n = features.num_frames();

  PlanContext context;
  context.database = fs::absolute(database.folder());
  context.query = fs::absolute(inputs.query_file);
  context.actor = fs::absolute(inputs.actor_file);
  context.camera_path_held = evaluation.camera_path_held;
  context.threads = threads;
  context.ms_per_frame = (stage_ms["candidates"].get<double>() + stage_ms["matching"].get<double>()) / n;
  stage_ms["total"] = total.ElapsedMs();
  context.stage_ms = stage_ms;
  return MakePlan(options, db, features, candidates, plan, context);
}

Plan RunRetrieve(const RetrieveCommandOptions& options) {
  options.retrieval.Check();
  ThreadLimit limit(options.threads);
  const Database database = Database::Open(options.database, /*read_only=*/true);
  RequireTracked(database);  // before its actor is looked for
  const Actor actor = LoadDatabaseActor(database, options.actor);
  const Query query = ReadQuery(options.query);
  RetrievalInputs inputs;
  inputs.database = &database;
  inputs.actor = &actor;
  inputs.actor_file = options.actor.empty() ? options.database / kDatabaseActorFileName : options.actor;
  inputs.query = &query;
  inputs.query_file = options.query;
  Plan plan = RetrievePlan(options.retrieval, inputs, options.threads);
  WritePlan(options.output, plan);
  if (!options.timeline.empty()) WritePlanTimeline(PlanTimelineOptions{}, plan, options.timeline);
  return plan;
}

}  // namespace vbc
