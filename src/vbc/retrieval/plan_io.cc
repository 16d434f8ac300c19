#include "vbc/retrieval/plan_io.h"

#include <fmt/format.h>

#include <limits>

#include "vbc/util/exception.h"
#include "vbc/util/limits.h"

namespace vbc {

namespace {

constexpr int64_t kMaxIndex = std::numeric_limits<int>::max();
constexpr double kMaxNumber = std::numeric_limits<double>::max();

// Reads the fields of a plan's entries; errors name the source and the entry ("frames[3].match").
class PlanReader {
 public:
  explicit PlanReader(std::string source) : source_(std::move(source)) {}

  static const Json* Find(const Json& object, const char* key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() || it->is_null() ? nullptr : &*it;
  }

  const Json& Object(const Json& parent, const char* key, const std::string& where) const {
    const Json* value = Find(parent, key);
    if (!value) throw InputError(source_, where, fmt::format("missing field '{}'", key));
    if (!value->is_object()) throw InputError(source_, Path(where, key), "an object expected");
    return *value;
  }

  int Int(const Json& object, const char* key, const std::string& where, int64_t min = 0,
          int64_t max = kMaxIndex) const {
    const Json* value = Find(object, key);
    if (!value) throw InputError(source_, where, fmt::format("missing field '{}'", key));
    return static_cast<int>(JsonToInt(*value, source_, Path(where, key), min, max));
  }
  std::optional<int> OptionalInt(const Json& object, const char* key, const std::string& where,
                                 int64_t min = 0, int64_t max = kMaxIndex) const {
    if (!Find(object, key)) return std::nullopt;
    return Int(object, key, where, min, max);
  }
  std::optional<double> OptionalNumber(const Json& object, const char* key, const std::string& where,
                                       double min = -kMaxNumber, double max = kMaxNumber) const {
    const Json* value = Find(object, key);
    if (!value) return std::nullopt;
    return JsonToNumber(*value, source_, Path(where, key), min, max);
  }
  std::optional<float> OptionalFloat(const Json& object, const char* key, const std::string& where,
                                     double min, double max) const {
    const std::optional<double> v = OptionalNumber(object, key, where, min, max);
    if (!v) return std::nullopt;
    return static_cast<float>(*v);
  }
  std::optional<bool> OptionalBool(const Json& object, const char* key, const std::string& where) const {
    const Json* value = Find(object, key);
    if (!value) return std::nullopt;
    if (!value->is_boolean()) throw InputError(source_, Path(where, key), "true or false expected");
    return value->get<bool>();
  }
  std::string String(const Json& object, const char* key, const std::string& where) const {
    const Json* value = Find(object, key);
    if (!value) return {};
    if (!value->is_string()) throw InputError(source_, Path(where, key), "a string expected");
    return value->get<std::string>();
  }
  const Json& Array(const Json& object, const char* key, const std::string& where) const {
    static const Json empty = Json::array();
    const Json* value = Find(object, key);
    if (!value) return empty;
    if (!value->is_array()) throw InputError(source_, Path(where, key), "an array expected");
    return *value;
  }

  // A REF; `with_frame` false for a sequence's source (no frame).
  PlanRef Ref(const Json& object, const std::string& where, bool with_frame = true) const {
    if (!object.is_object())
      throw InputError(source_, where, "a source reference (db_sequence_id, frame, camera_index) expected");
    PlanRef r;
    r.sequence_id = Int(object, "db_sequence_id", where);
    r.camera_index = Int(object, "camera_index", where);
    if (with_frame) r.frame = Int(object, "frame", where);
    r.sequence = String(object, "db_sequence", where);
    r.camera = String(object, "camera", where);
    return r;
  }
  std::vector<PlanRef> Refs(const Json& object, const char* key, const std::string& where) const {
    std::vector<PlanRef> refs;
    const Json& list = Array(object, key, where);
    for (size_t i = 0; i < list.size(); ++i) refs.push_back(Ref(list[i], fmt::format("{}.{}[{}]", where, key, i)));
    return refs;
  }
  PlanCandidate Candidate(const Json& object, const std::string& where) const {
    PlanCandidate c;
    c.ref = Ref(object, where);
    c.rank = OptionalInt(object, "rank", where);
    c.v = OptionalInt(object, "V", where);
    c.d = OptionalFloat(object, "D", where, 0, kMaxNumber);
    return c;
  }

  const std::string& source() const { return source_; }
  static std::string Path(const std::string& where, const char* key) {
    return where.empty() ? key : where + "." + key;
  }

 private:
  std::string source_;
};

PlanSequence ReadSequence(const PlanReader& r, const Json& j, int s, int num_frames) {
  const std::string where = fmt::format("sequences[{}]", s);
  PlanSequence e;
  e.index = r.OptionalInt(j, "index", where).value_or(s);
  e.target_first = r.Int(j, "target_first", where);
  e.target_last = r.Int(j, "target_last", where);
  if (e.target_last < e.target_first || e.target_last >= num_frames)
    throw InputError(r.source(), where,
                     fmt::format("target range {}-{} outside the {} target frames", e.target_first,
                                 e.target_last, num_frames));
  e.source = r.Ref(j, where, /*with_frame=*/false);
  e.db_first_frame = r.OptionalInt(j, "db_first_frame", where);
  e.db_last_frame = r.OptionalInt(j, "db_last_frame", where);
  e.lambda = r.OptionalNumber(j, "lambda", where);
  e.log_lambda = r.OptionalNumber(j, "log_lambda", where);
  e.e_dis = r.OptionalNumber(j, "e_dis", where);
  e.mean_rank = r.OptionalNumber(j, "mean_rank", where);
  e.alpha_dis = r.OptionalNumber(j, "alpha_dis", where);
  return e;
}

PlanTransition ReadTransition(const PlanReader& r, const Json& j, int i) {
  const std::string where = fmt::format("transitions[{}]", i);
  PlanTransition e;
  e.index = r.OptionalInt(j, "index", where).value_or(i);
  e.from = r.Int(j, "from", where, -1);
  e.to = r.Int(j, "to", where, -1);
  e.at = r.Int(j, "at", where);
  e.from_hold = r.OptionalInt(j, "from_hold", where);
  e.to_hold = r.OptionalInt(j, "to_hold", where);
  const Json* window = PlanReader::Find(j, "window");
  if (!window || !window->is_array() || window->size() != 2)
    throw InputError(r.source(), where, "\"window\": [begin, end) expected");
  e.window_begin = static_cast<int>(JsonToInt((*window)[0], r.source(), where + ".window[0]", 0, kMaxIndex));
  e.window_end = static_cast<int>(JsonToInt((*window)[1], r.source(), where + ".window[1]", 0, kMaxIndex));
  return e;
}

PlanTargetFrame ReadFrame(const PlanReader& r, const Json& j, int t, int num_sequences) {
  const std::string where = fmt::format("frames[{}]", t);
  if (!j.is_object()) throw InputError(r.source(), where, "an object expected");
  PlanTargetFrame f;
  f.target = r.Int(j, "target", where);
  if (f.target != t) throw InputError(r.source(), where, fmt::format("target {} expected", t));
  const Json* how = PlanReader::Find(j, "how");
  if (!how || !how->is_string() || (*how != "sequence_to_sequence" && *how != "frame_to_sequence"))
    throw InputError(r.source(), where, "\"how\": \"sequence_to_sequence\" or \"frame_to_sequence\" expected");
  f.sequence_to_sequence = *how == "sequence_to_sequence";
  f.sequence = r.OptionalInt(j, "sequence", where);
  if (f.sequence && num_sequences > 0 && *f.sequence >= num_sequences)
    throw InputError(r.source(), where, fmt::format("sequence {} but the plan has {}", *f.sequence, num_sequences));
  // -1 stands for none in the plans of some writers.
  f.hold_start = r.OptionalInt(j, "hold_start", where, -1);
  if (f.hold_start == -1) f.hold_start.reset();
  f.match = r.Candidate(r.Object(j, "match", where), where + ".match");
  f.other_cameras = r.Refs(j, "other_cameras", where);
  if (const Json* head = PlanReader::Find(j, "head")) {
    PlanHead h;
    h.ref = r.Ref(*head, where + ".head");
    h.v = r.OptionalInt(*head, "V", where + ".head");
    h.query_face_facets = r.OptionalInt(*head, "query_face_facets", where + ".head");
    h.hold_start = r.OptionalInt(*head, "hold_start", where + ".head", -1);
    f.head = std::move(h);
  }
  if (const Json* transition = PlanReader::Find(j, "transition")) {
    const std::string at = where + ".transition";
    PlanBlend b;
    b.transition = r.Int(*transition, "index", at);
    b.partner = r.Ref(r.Object(*transition, "partner", at), at + ".partner");
    b.partner_weight = r.OptionalFloat(*transition, "partner_weight", at, 0, 1);
    f.transition = std::move(b);
  }
  if (const Json* best = PlanReader::Find(j, "best_frame")) {
    const std::string at = where + ".best_frame";
    PlanBestFrame b;
    b.match = r.Candidate(r.Object(*best, "match", at), at + ".match");
    b.other_cameras = r.Refs(*best, "other_cameras", at);
    f.best_frame = std::move(b);
  }
  const Json& alternates = r.Array(j, "alternates", where);
  for (size_t i = 0; i < alternates.size(); ++i)
    f.alternates.push_back(r.Candidate(alternates[i], fmt::format("{}.alternates[{}]", where, i)));
  f.query_visible_facets = r.OptionalInt(j, "query_visible_facets", where);
  return f;
}

PlanRunInfo ReadRunInfo(const PlanReader& r, const Json& summary) {
  PlanRunInfo run;
  run.ms_per_frame = r.OptionalNumber(summary, "ms_per_frame", "summary", 0, kMaxNumber);
  if (const Json* stage_ms = PlanReader::Find(summary, "stage_ms")) {
    if (!stage_ms->is_object()) throw InputError(r.source(), "summary.stage_ms", "an object expected");
    run.stage_ms = *stage_ms;
  }
  run.threads = r.OptionalInt(summary, "threads", "summary");
  run.database_frame_views = r.OptionalInt(summary, "database_frame_views", "summary");
  run.database_frames = r.OptionalInt(summary, "database_frames", "summary");
  run.camera_path_held = r.OptionalBool(summary, "camera_path_held", "summary");
  return run;
}

std::optional<PlanNormalizers> ReadNormalizers(const PlanReader& r, const Json& json) {
  const Json* normalizers = PlanReader::Find(json, "normalizers");
  if (!normalizers) return std::nullopt;
  PlanNormalizers n;
  n.n_skel = r.OptionalNumber(*normalizers, "n_skel", "normalizers").value_or(1);
  n.n_cam = r.OptionalNumber(*normalizers, "n_cam", "normalizers").value_or(1);
  const Json& sigma = r.Array(*normalizers, "sigma_m", "normalizers");
  for (size_t i = 0; i < sigma.size(); ++i)
    n.sigma_m.push_back(static_cast<float>(
        JsonToNumber(sigma[i], r.source(), fmt::format("normalizers.sigma_m[{}]", i), 0, kMaxNumber)));
  return n;
}

Json RefJson(const PlanRef& ref) {
  Json j = {{"db_sequence_id", ref.sequence_id}, {"camera_index", ref.camera_index}};
  if (ref.frame >= 0) j["frame"] = ref.frame;
  if (!ref.sequence.empty()) j["db_sequence"] = ref.sequence;
  if (!ref.camera.empty()) j["camera"] = ref.camera;
  return j;
}

Json RefsJson(const std::vector<PlanRef>& refs) {
  Json list = Json::array();
  for (const PlanRef& r : refs) list.push_back(RefJson(r));
  return list;
}

Json CandidateJson(const PlanCandidate& c) {
  Json j = RefJson(c.ref);
  if (c.rank) j["rank"] = *c.rank;
  if (c.v) j["V"] = *c.v;
  if (c.d) j["D"] = *c.d;
  return j;
}

template <typename T>
Json OrNull(const std::optional<T>& value) {
  return value ? Json(*value) : Json(nullptr);
}

template <typename T>
void PutIf(Json* object, const char* key, const std::optional<T>& value) {
  if (value) (*object)[key] = *value;
}

Json SummaryJson(const Plan& plan) {
  const int seq_frames = plan.NumSequenceFrames(), frame_frames = plan.NumFrameToSequenceFrames();
  Json s;
  s["frames"] = plan.num_frames();
  s["seq_to_seq_frames"] = seq_frames;
  s["frame_to_seq_frames"] = frame_frames;
  s["sequences"] = plan.sequences.size();
  s["transitions"] = plan.transitions.size();
  s["holds"] = plan.NumHolds();
  s["frame_to_seq_per_seq_to_seq"] =
      seq_frames > 0 ? Json(static_cast<double>(frame_frames) / seq_frames) : Json(nullptr);
  PutIf(&s, "ms_per_frame", plan.run.ms_per_frame);
  s["stage_ms"] = plan.run.stage_ms;
  PutIf(&s, "threads", plan.run.threads);
  PutIf(&s, "database_frame_views", plan.run.database_frame_views);
  PutIf(&s, "database_frames", plan.run.database_frames);
  PutIf(&s, "camera_path_held", plan.run.camera_path_held);
  return s;
}

Json SequenceJson(const PlanSequence& e) {
  Json j = RefJson(e.source);
  j["index"] = e.index;
  j["target_first"] = e.target_first;
  j["target_last"] = e.target_last;
  j["length"] = e.length();
  PutIf(&j, "lambda", e.lambda);
  PutIf(&j, "log_lambda", e.log_lambda);
  PutIf(&j, "e_dis", e.e_dis);
  PutIf(&j, "mean_rank", e.mean_rank);
  PutIf(&j, "alpha_dis", e.alpha_dis);
  PutIf(&j, "db_first_frame", e.db_first_frame);
  PutIf(&j, "db_last_frame", e.db_last_frame);
  return j;
}

Json TransitionJson(const PlanTransition& t) {
  return {{"index", t.index},       {"from", t.from},
          {"to", t.to},             {"from_hold", OrNull(t.from_hold)},
          {"to_hold", OrNull(t.to_hold)}, {"at", t.at},
          {"window", {t.window_begin, t.window_end}}};
}

Json FrameJson(const PlanTargetFrame& f) {
  Json j;
  j["target"] = f.target;
  j["how"] = f.sequence_to_sequence ? "sequence_to_sequence" : "frame_to_sequence";
  j["sequence"] = OrNull(f.sequence);
  j["hold_start"] = OrNull(f.hold_start);
  j["match"] = CandidateJson(f.match);
  j["other_cameras"] = RefsJson(f.other_cameras);
  if (f.head) {
    Json head = RefJson(f.head->ref);
    PutIf(&head, "V", f.head->v);
    PutIf(&head, "query_face_facets", f.head->query_face_facets);
    PutIf(&head, "hold_start", f.head->hold_start);
    j["head"] = std::move(head);
  }
  if (f.transition) {
    Json t = {{"index", f.transition->transition}, {"partner", RefJson(f.transition->partner)}};
    PutIf(&t, "partner_weight", f.transition->partner_weight);
    j["transition"] = std::move(t);
  } else {
    j["transition"] = nullptr;
  }
  if (f.best_frame)
    j["best_frame"] = {{"match", CandidateJson(f.best_frame->match)}, {"other_cameras", RefsJson(f.best_frame->other_cameras)}};
  Json alternates = Json::array();
  for (const PlanCandidate& a : f.alternates) alternates.push_back(CandidateJson(a));
  j["alternates"] = std::move(alternates);
  PutIf(&j, "query_visible_facets", f.query_visible_facets);
  return j;
}

}  // namespace

Plan PlanFromJson(const Json& json, const std::string& source) {
  const PlanReader r(source);
  // (value() with a default throws a JSON type_error when the field is not a string.)
  if (!json.is_object() || !json.contains("format") || json["format"] != "vbc-plan")
    throw InputError(source, "", "not a vbc plan (\"format\": \"vbc-plan\" expected)");
  Plan plan;
  // Checked: get<int>() of 1e44 is undefined behaviour (UBSan; a plan fuzz finding).
  plan.version = static_cast<int>(GetJsonInt(json, "version", source, 0, 1 << 20));
  if (plan.version > kPlanFormatVersion)
    throw InputError(source, "", fmt::format("plan format version {} is newer than this vbc ({})", plan.version,
                                             kPlanFormatVersion));
  const Json* frames = PlanReader::Find(json, "frames");
  if (!frames || !frames->is_array() || frames->empty()) throw InputError(source, "", "the plan has no \"frames\"");
  const Json& summary = r.Object(json, "summary", "");
  if (GetJsonInt(summary, "frames", source, 0, kMaxMotionFrames) != static_cast<int64_t>(frames->size()))
    throw InputError(source, "", fmt::format("summary.frames {} but {} frame entries", summary["frames"].dump(),
                                             frames->size()));
  const int n = static_cast<int>(frames->size());
  plan.database = r.String(json, "database", "");
  plan.query = r.String(json, "query", "");
  plan.actor = r.String(json, "actor", "");
  if (const Json* options = PlanReader::Find(json, "options")) plan.options = *options;
  plan.normalizers = ReadNormalizers(r, json);
  plan.run = ReadRunInfo(r, summary);
  const Json& sequences = r.Array(json, "sequences", "");
  for (size_t s = 0; s < sequences.size(); ++s)
    plan.sequences.push_back(ReadSequence(r, sequences[s], static_cast<int>(s), n));
  const Json& transitions = r.Array(json, "transitions", "");
  for (size_t i = 0; i < transitions.size(); ++i)
    plan.transitions.push_back(ReadTransition(r, transitions[i], static_cast<int>(i)));
  for (int t = 0; t < n; ++t)
    plan.frames.push_back(ReadFrame(r, (*frames)[t], t, static_cast<int>(plan.sequences.size())));
  return plan;
}

Plan ReadPlan(const std::filesystem::path& path) { return PlanFromJson(ReadJsonFile(path), path.string()); }

Json PlanToJson(const Plan& plan) {
  Json json;
  json["format"] = "vbc-plan";
  json["version"] = plan.version;
  if (!plan.database.empty()) json["database"] = plan.database;
  if (!plan.query.empty()) json["query"] = plan.query;
  if (!plan.actor.empty()) json["actor"] = plan.actor;
  if (!plan.options.is_null()) json["options"] = plan.options;
  if (plan.normalizers)
    json["normalizers"] = {{"n_skel", plan.normalizers->n_skel},
                           {"n_cam", plan.normalizers->n_cam},
                           {"sigma_m", plan.normalizers->sigma_m}};
  json["summary"] = SummaryJson(plan);
  Json sequences = Json::array();
  for (const PlanSequence& s : plan.sequences) sequences.push_back(SequenceJson(s));
  json["sequences"] = std::move(sequences);
  Json transitions = Json::array();
  for (const PlanTransition& t : plan.transitions) transitions.push_back(TransitionJson(t));
  json["transitions"] = std::move(transitions);
  Json frames = Json::array();
  for (const PlanTargetFrame& f : plan.frames) frames.push_back(FrameJson(f));
  json["frames"] = std::move(frames);
  return json;
}

void WritePlan(const std::filesystem::path& path, const Plan& plan) { WriteJsonFile(path, PlanToJson(plan)); }

}  // namespace vbc
