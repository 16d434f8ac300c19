#include "vbc/retrieval/plan_view_parse.h"

#include <fmt/format.h>

#include <algorithm>

#include "vbc/util/exception.h"

namespace vbc::plan_view_internal {
namespace {

// The plan may come from a file or from memory; errors name the entry inside it.
constexpr char kSource[] = "plan";

// ---- Reading the plan ------------------------------------------------------------------------

const Json* Find(const Json& object, const char* key) {
  if (!object.is_object()) return nullptr;
  const auto it = object.find(key);
  return it == object.end() || it->is_null() ? nullptr : &*it;
}

template <typename T>
T Get(const Json& object, const char* key, const std::string& where) {
  const Json* value = Find(object, key);
  if (!value) throw InputError(kSource, where, fmt::format("missing field '{}'", key));
  try {
    return value->get<T>();
  } catch (const Json::exception&) {
    throw InputError(kSource, where,
                     fmt::format("field '{}' has the wrong type ({})", key, value->type_name()));
  }
}

template <typename T>
T GetOr(const Json& object, const char* key, T fallback, const std::string& where) {
  return Find(object, key) ? Get<T>(object, key, where) : fallback;
}

SourceRef ParseRef(const Json& object, const std::string& where) {
  if (!object.is_object()) throw InputError(kSource, where, "an object expected");
  SourceRef ref;
  ref.valid = true;
  ref.sequence_id = Get<int>(object, "db_sequence_id", where);
  ref.camera_index = Get<int>(object, "camera_index", where);
  ref.frame = GetOr<int>(object, "frame", -1, where);
  ref.sequence =
      GetOr<std::string>(object, "db_sequence", fmt::format("seq{}", ref.sequence_id), where);
  ref.camera = GetOr<std::string>(object, "camera", fmt::format("cam{}", ref.camera_index), where);
  return ref;
}

}  // namespace

ParsedPlan ParsePlan(const Json& plan) {
  if (!plan.is_object()) throw InputError(kSource, "", "a JSON object expected");
  const Json* frames = Find(plan, "frames");
  if (!frames || !frames->is_array() || frames->empty())
    throw InputError(kSource, "", "the plan has no \"frames\" (a non-empty array expected)");
  ParsedPlan p;
  p.database = GetOr<std::string>(plan, "database", "", "");
  p.query = GetOr<std::string>(plan, "query", "", "");
  const int n = static_cast<int>(frames->size());

  if (const Json* sequences = Find(plan, "sequences")) {
    for (size_t s = 0; s < sequences->size(); ++s) {
      const std::string where = fmt::format("sequences[{}]", s);
      const Json& j = (*sequences)[s];
      SequenceEntry e;
      e.index = GetOr<int>(j, "index", static_cast<int>(s), where);
      e.first = Get<int>(j, "target_first", where);
      e.last = Get<int>(j, "target_last", where);
      if (e.first < 0 || e.last < e.first || e.last >= n)
        throw InputError(
            kSource, where,
            fmt::format("target range {}-{} outside the {} target frames", e.first, e.last, n));
      e.source = ParseRef(j, where);
      e.db_first = GetOr<int>(j, "db_first_frame", -1, where);
      e.db_last = GetOr<int>(j, "db_last_frame", -1, where);
      e.lambda = GetOr<double>(j, "lambda", kNaN, where);
      e.e_dis = GetOr<double>(j, "e_dis", kNaN, where);
      e.mean_rank = GetOr<double>(j, "mean_rank", kNaN, where);
      p.sequences.push_back(std::move(e));
    }
  }
  if (const Json* transitions = Find(plan, "transitions")) {
    for (size_t i = 0; i < transitions->size(); ++i) {
      const std::string where = fmt::format("transitions[{}]", i);
      const Json& j = (*transitions)[i];
      TransitionEntry e;
      e.index = GetOr<int>(j, "index", static_cast<int>(i), where);
      e.from = Get<int>(j, "from", where);
      e.to = Get<int>(j, "to", where);
      e.at = Get<int>(j, "at", where);
      const Json* window = Find(j, "window");
      if (!window || !window->is_array() || window->size() != 2 || !(*window)[0].is_number() ||
          !(*window)[1].is_number())
        throw InputError(kSource, where, "\"window\": [begin, end) expected");
      e.begin = std::clamp((*window)[0].get<int>(), 0, n);
      e.end = std::clamp((*window)[1].get<int>(), e.begin, n);
      p.transitions.push_back(e);
    }
  }

  const int num_sequences = static_cast<int>(p.sequences.size());
  for (int t = 0; t < n; ++t) {
    const std::string where = fmt::format("frames[{}]", t);
    const Json& j = (*frames)[t];
    if (GetOr<int>(j, "target", t, where) != t)
      throw InputError(kSource, where, fmt::format("target {} expected", t));
    FrameEntry f;
    const std::string how = Get<std::string>(j, "how", where);
    if (how != "sequence_to_sequence" && how != "frame_to_sequence")
      throw InputError(kSource, where,
                       "how = '" + how + "': sequence_to_sequence or frame_to_sequence expected");
    f.seq_to_seq = how == "sequence_to_sequence";
    f.sequence = GetOr<int>(j, "sequence", -1, where);
    if (f.sequence >= num_sequences && num_sequences > 0)
      throw InputError(kSource, where,
                       fmt::format("sequence {} but the plan has {}", f.sequence, num_sequences));
    f.hold_start = GetOr<int>(j, "hold_start", -1, where);
    const Json* match = Find(j, "match");
    if (!match) throw InputError(kSource, where, "missing field 'match'");
    f.match = ParseRef(*match, where + ".match");
    f.rank = GetOr<int>(*match, "rank", 0, where + ".match");
    f.v = GetOr<double>(*match, "V", kNaN, where + ".match");
    f.d = GetOr<double>(*match, "D", kNaN, where + ".match");
    if (const Json* head = Find(j, "head")) {
      f.head = ParseRef(*head, where + ".head");
      f.head_v = GetOr<double>(*head, "V", kNaN, where + ".head");
    }
    if (const Json* transition = Find(j, "transition")) {
      f.transition = Get<int>(*transition, "index", where + ".transition");
      if (const Json* partner = Find(*transition, "partner"))
        f.partner = ParseRef(*partner, where + ".transition.partner");
      f.partner_weight = GetOr<double>(*transition, "partner_weight", 0.0, where + ".transition");
    }
    p.seq_frames += f.seq_to_seq;
    p.holds += !f.seq_to_seq && f.hold_start == t;
    p.frames.push_back(std::move(f));
  }

  if (const Json* summary = Find(plan, "summary")) {
    p.ms_per_frame = GetOr<double>(*summary, "ms_per_frame", kNaN, "summary");
    if (const Json* stage_ms = Find(*summary, "stage_ms")) p.stage_ms = *stage_ms;
  }
  return p;
}

}  // namespace vbc::plan_view_internal
