#include "vbc/retrieval/make_plan.h"

#include <algorithm>
#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

PlanRef ViewRef(const RetrievalDatabase& db, int view) {
  const SequenceInfo& s = db.sequences[db.sequence_index[view]];
  const int camera = db.views.cameras[view];
  PlanRef r;
  r.sequence_id = s.id;
  r.sequence = s.name;
  r.frame = db.views.frames[view];
  r.camera_index = camera;
  r.camera = db.camera_names[camera];
  return r;
}

std::vector<PlanRef> RefList(const RetrievalDatabase& db, const std::vector<int>& views) {
  std::vector<PlanRef> list;
  for (int v : views) list.push_back(ViewRef(db, v));
  return list;
}

std::optional<int> IfSet(int value) { return value >= 0 ? std::optional<int>(value) : std::nullopt; }

PlanSequence SequenceOf(const RetrievalDatabase& db, const RetrievalPlan& plan, int s) {
  const ChosenSequence& c = plan.sequences[s];
  PlanSequence e;
  e.index = s;
  e.target_first = c.first_target;
  e.target_last = c.last_target;
  e.source = ViewRef(db, c.first_view);
  e.source.frame = -1;
  e.lambda = std::exp(c.log_score);
  e.log_lambda = c.log_score;
  e.e_dis = c.e_dis;
  e.mean_rank = c.mean_rank;
  e.alpha_dis = c.alpha_dis;
  e.db_first_frame = db.views.frames[c.first_view];
  e.db_last_frame = db.views.frames[plan.matches[c.last_target].view];
  return e;
}

PlanTargetFrame FrameOf(const RetrievalDatabase& db, const QueryFeatures& query,
                        const std::vector<Candidate>& candidates, const RetrievalPlan& plan, int t) {
  const FrameMatch& m = plan.matches[t];
  PlanTargetFrame f;
  f.target = t;
  f.sequence_to_sequence = m.kind == MatchKind::kSequence;
  f.sequence = IfSet(m.sequence);
  f.hold_start = IfSet(m.hold_start);
  f.match = {ViewRef(db, m.view), m.rank, m.visibility, m.distance};
  f.other_cameras = RefList(db, plan.other_views[t]);
  const HeadSource& h = plan.heads[t];
  f.head = PlanHead{ViewRef(db, h.view), h.visibility, h.query_face_facets, h.hold_start};
  const FrameBlend& b = plan.blends[t];
  if (b.transition >= 0) f.transition = PlanBlend{b.transition, ViewRef(db, b.partner_view), b.partner_weight};
  f.best_frame = PlanBestFrame{{ViewRef(db, plan.best_frame[t]), 1, candidates.front().visibility, std::nullopt},
                               RefList(db, plan.best_frame_others[t])};
  for (int view : plan.alternates[t]) {
    const auto c = std::find_if(candidates.begin(), candidates.end(), [&](const Candidate& k) { return k.view == view; });
    VBC_CHECK(c != candidates.end());
    f.alternates.push_back({ViewRef(db, view), c->rank, c->visibility, c->distance});
  }
  f.query_visible_facets = static_cast<int>(query.visible[t].Count());
  return f;
}

}  // namespace

Plan MakePlan(const RetrievalOptions& options, const RetrievalDatabase& db, const QueryFeatures& query,
              const std::vector<std::vector<Candidate>>& candidates, const RetrievalPlan& plan,
              const PlanContext& context) {
  Plan out;
  out.database = context.database.string();
  out.query = context.query.string();
  out.actor = context.actor.string();
  out.options = options.ToJson();
  out.normalizers = PlanNormalizers{db.skel_normalizer, db.cam_normalizer,
                                    std::vector<float>(db.sigma.begin(), db.sigma.end())};
  out.run.ms_per_frame = context.ms_per_frame;
  out.run.stage_ms = context.stage_ms;
  out.run.threads = context.threads;
  out.run.database_frame_views = static_cast<int>(db.size());
  out.run.database_frames = static_cast<int>(db.num_groups());
  out.run.camera_path_held = context.camera_path_held;
  for (size_t s = 0; s < plan.sequences.size(); ++s) out.sequences.push_back(SequenceOf(db, plan, static_cast<int>(s)));
  for (size_t i = 0; i < plan.transitions.size(); ++i) {
    const Transition& t = plan.transitions[i];
    out.transitions.push_back({static_cast<int>(i), t.from_sequence, t.to_sequence, t.at, t.window_begin,
                               t.window_end, IfSet(t.from_hold), IfSet(t.to_hold)});
  }
  for (int t = 0; t < static_cast<int>(plan.matches.size()); ++t)
    out.frames.push_back(FrameOf(db, query, candidates[t], plan, t));
  return out;
}

}  // namespace vbc
