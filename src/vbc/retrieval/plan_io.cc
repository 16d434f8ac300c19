#include "vbc/retrieval/plan_io.h"

#include <algorithm>

#include "vbc/util/exception.h"
#include "vbc/util/limits.h"

namespace vbc {

namespace {

Json ViewRef(const RetrievalDatabase& db, int view) {
  const SequenceInfo& s = db.sequences[db.sequence_index[view]];
  const int camera = db.views.cameras[view];
  return {{"db_sequence", s.name},
          {"db_sequence_id", s.id},
          {"frame", db.views.frames[view]},
          {"camera", db.camera_names[camera]},
          {"camera_index", camera}};
}

Json RefList(const RetrievalDatabase& db, const std::vector<int>& views) {
  Json list = Json::array();
  for (int v : views) list.push_back(ViewRef(db, v));
  return list;
}

Json OrNull(int value) { return value >= 0 ? Json(value) : Json(nullptr); }

}  // namespace

Json PlanToJson(const RetrievalOptions& options, const RetrievalDatabase& db,
                const QueryFeatures& query, const std::vector<std::vector<Candidate>>& candidates,
                const RetrievalPlan& plan, const PlanContext& context) {
  const int n = static_cast<int>(plan.matches.size());
  Json json;
  json["format"] = "vbc-plan";
  json["version"] = kPlanFormatVersion;
  json["database"] = context.database.string();
  json["query"] = context.query.string();
  json["actor"] = context.actor.string();
  json["options"] = options.ToJson();
  json["normalizers"] = {{"n_skel", db.skel_normalizer},
                         {"n_cam", db.cam_normalizer},
                         {"sigma_m", std::vector<float>(db.sigma.begin(), db.sigma.end())}};

  const int seq_frames = plan.NumFrames(MatchKind::kSequence);
  const int frame_frames = plan.NumFrames(MatchKind::kFrame);
  int holds = 0;
  for (int t = 0; t < n; ++t) {
    holds += plan.matches[t].kind == MatchKind::kFrame && plan.matches[t].hold_start == t;
  }
  Json summary;
  summary["frames"] = n;
  summary["seq_to_seq_frames"] = seq_frames;
  summary["frame_to_seq_frames"] = frame_frames;
  summary["sequences"] = plan.sequences.size();
  summary["transitions"] = plan.transitions.size();
  summary["holds"] = holds;
  summary["frame_to_seq_per_seq_to_seq"] =
      seq_frames > 0 ? Json(static_cast<double>(frame_frames) / seq_frames) : Json(nullptr);
  summary["ms_per_frame"] = context.ms_per_frame;
  summary["stage_ms"] = context.stage_ms;
  summary["threads"] = context.threads;
  summary["database_frame_views"] = db.size();
  summary["database_frames"] = db.num_groups();
  summary["camera_path_held"] = context.camera_path_held;
  json["summary"] = summary;

  Json sequences = Json::array();
  for (size_t s = 0; s < plan.sequences.size(); ++s) {
    const ChosenSequence& c = plan.sequences[s];
    const int last_view = plan.matches[c.last_target].view;
    Json entry = ViewRef(db, c.first_view);
    entry.erase("frame");
    entry["index"] = s;
    entry["target_first"] = c.first_target;
    entry["target_last"] = c.last_target;
    entry["length"] = c.length();
    entry["lambda"] = std::exp(c.log_score);
    entry["log_lambda"] = c.log_score;
    entry["e_dis"] = c.e_dis;
    entry["mean_rank"] = c.mean_rank;
    entry["alpha_dis"] = c.alpha_dis;
    entry["db_first_frame"] = db.views.frames[c.first_view];
    entry["db_last_frame"] = db.views.frames[last_view];
    sequences.push_back(entry);
  }
  json["sequences"] = sequences;

  Json transitions = Json::array();
  for (size_t i = 0; i < plan.transitions.size(); ++i) {
    const Transition& t = plan.transitions[i];
    transitions.push_back({{"index", i},
                           {"from", t.from_sequence},
                           {"to", t.to_sequence},
                           {"from_hold", OrNull(t.from_hold)},
                           {"to_hold", OrNull(t.to_hold)},
                           {"at", t.at},
                           {"window", {t.window_begin, t.window_end}}});
  }
  json["transitions"] = transitions;

  Json frames = Json::array();
  for (int t = 0; t < n; ++t) {
    const FrameMatch& m = plan.matches[t];
    Json f;
    f["target"] = t;
    f["how"] = ToString(m.kind);
    f["sequence"] = OrNull(m.sequence);
    f["hold_start"] = OrNull(m.hold_start);
    Json match = ViewRef(db, m.view);
    match["rank"] = m.rank;
    match["V"] = m.visibility;
    match["D"] = m.distance;
    f["match"] = match;
    f["other_cameras"] = RefList(db, plan.other_views[t]);
    const HeadSource& h = plan.heads[t];
    Json head = ViewRef(db, h.view);
    head["V"] = h.visibility;
    head["query_face_facets"] = h.query_face_facets;
    head["hold_start"] = h.hold_start;
    f["head"] = head;
    const FrameBlend& b = plan.blends[t];
    if (b.transition >= 0) {
      f["transition"] = {{"index", b.transition},
                         {"partner", ViewRef(db, b.partner_view)},
                         {"partner_weight", b.partner_weight}};
    } else {
      f["transition"] = nullptr;
    }
    Json best = ViewRef(db, plan.best_frame[t]);
    best["rank"] = 1;
    best["V"] = candidates[t].front().visibility;
    f["best_frame"] = {{"match", best}, {"other_cameras", RefList(db, plan.best_frame_others[t])}};
    Json alternates = Json::array();
    for (int view : plan.alternates[t]) {
      const auto c = std::find_if(candidates[t].begin(), candidates[t].end(),
                                  [&](const Candidate& k) { return k.view == view; });
      VBC_CHECK(c != candidates[t].end());
      Json a = ViewRef(db, view);
      a["rank"] = c->rank;
      a["V"] = c->visibility;
      a["D"] = c->distance;
      alternates.push_back(std::move(a));
    }
    f["alternates"] = std::move(alternates);
    f["query_visible_facets"] = query.visible[t].Count();
    frames.push_back(std::move(f));
  }
  json["frames"] = std::move(frames);
  return json;
}

Json ReadPlanJson(const std::filesystem::path& path) {
  const std::string source = path.string();
  Json json = ReadJsonFile(path);
  // (value() with a default throws a JSON type_error when the field is not a string.)
  if (!json.is_object() || !json.contains("format") || json["format"] != "vbc-plan")
    throw InputError(source, "", "not a vbc plan (\"format\": \"vbc-plan\" expected)");
  // Checked: get<int>() of 1e44 is undefined behaviour (UBSan; a plan fuzz finding).
  const int64_t version = GetJsonInt(json, "version", source, 0, 1 << 20);
  if (version > kPlanFormatVersion)
    throw InputError(source, "",
                     fmt::format("plan format version {} is newer than this vbc ({})", version,
                                 kPlanFormatVersion));
  const Json& frames = json.contains("frames") ? json["frames"] : Json();
  if (!frames.is_array() || frames.empty())
    throw InputError(source, "", "the plan has no \"frames\"");
  const Json summary = GetJsonField<Json>(json, "summary", source);
  if (GetJsonInt(summary, "frames", source, 0, kMaxMotionFrames) != static_cast<int64_t>(frames.size()))
    throw InputError(source, "", fmt::format("summary.frames {} but {} frame entries",
                                             summary["frames"].dump(), frames.size()));
  for (size_t i = 0; i < frames.size(); ++i) {
    const Json& f = frames[i];
    const auto is_int = [](const Json& o, const char* key) { return o.contains(key) && o[key].is_number_integer(); };
    if (!f.is_object() || !f.contains("match") || !f["match"].is_object() || !is_int(f["match"], "db_sequence_id") ||
        !is_int(f["match"], "frame") || !is_int(f["match"], "camera_index") || !is_int(f, "target") ||
        f["target"].get<int64_t>() != static_cast<int64_t>(i))
      throw InputError(source, fmt::format("frames[{}]", i),
                       "malformed entry (target, match.db_sequence_id/frame/camera_index expected)");
  }
  return json;
}

}  // namespace vbc
