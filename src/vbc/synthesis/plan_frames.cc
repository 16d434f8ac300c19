#include "vbc/synthesis/plan_frames.h"

#include <limits>
#include <map>

#include "vbc/util/exception.h"

namespace vbc {

std::vector<PlanFrame> ParsePlanFrames(const Json& plan, const Database& database, const std::string& source) {
  std::map<int, int> frames_of_sequence;
  for (const SequenceInfo& s : database.Sequences()) frames_of_sequence[s.id] = s.num_frames;
  const int cameras = database.NumCameras();
  auto ref = [&](const Json& j, const std::string& where) {
    SourceRef r;
    if (!j.is_object() || !j.contains("db_sequence_id") || !j.contains("frame") || !j.contains("camera_index"))
      throw InputError(source, where, "malformed source reference (db_sequence_id, frame, camera_index expected)");
    constexpr int64_t kMaxIndex = std::numeric_limits<int>::max();
    r.sequence_id = static_cast<int>(JsonToInt(j["db_sequence_id"], source, where + ".db_sequence_id", 0, kMaxIndex));
    r.frame = static_cast<int>(JsonToInt(j["frame"], source, where + ".frame", 0, kMaxIndex));
    r.camera = static_cast<int>(JsonToInt(j["camera_index"], source, where + ".camera_index", 0, kMaxIndex));
    auto it = frames_of_sequence.find(r.sequence_id);
    if (it == frames_of_sequence.end())
      throw InputError(source, where,
                       fmt::format("database sequence id {} is not in {} (a plan of another database?)",
                                   r.sequence_id, database.folder().string()));
    if (r.frame < 0 || r.frame >= it->second || r.camera < 0 || r.camera >= cameras)
      throw InputError(source, where,
                       fmt::format("frame {} camera {} is outside the database ({} frames, {} cameras)",
                                   r.frame, r.camera, it->second, cameras));
    if (j.contains("camera") && j["camera"].is_string() &&
        j["camera"].get<std::string>() != database.Cameras()[r.camera].name)
      throw InputError(source, where,
                       fmt::format("camera '{}' is '{}' in the database (a plan of another database?)",
                                   j["camera"].get<std::string>(), database.Cameras()[r.camera].name));
    return r;
  };
  std::vector<PlanFrame> out;
  const Json& frames = plan.at("frames");
  int run_start = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Json& f = frames[i];
    const std::string where = fmt::format("frames[{}]", i);
    PlanFrame p;
    p.target = static_cast<int>(i);
    // (Not value(): with a default it throws a JSON type_error for a field of another type.)
    p.sequence_to_sequence = f.contains("how") && f["how"] == "sequence_to_sequence";
    p.match = ref(f.at("match"), where + ".match");
    for (const Json& o : f.value("other_cameras", Json::array())) p.others.push_back(ref(o, where + ".other_cameras"));
    if (f.contains("head") && f["head"].is_object()) p.head = ref(f["head"], where + ".head");
    if (f.contains("transition") && f["transition"].is_object()) {
      const Json& transition = f["transition"];
      if (!transition.contains("partner")) throw InputError(source, where + ".transition", "has no \"partner\"");
      p.partner = ref(transition["partner"], where + ".transition.partner");
      if (transition.contains("partner_weight"))
        p.partner_weight = JsonToNumber(transition["partner_weight"], source, where + ".transition.partner_weight", 0, 1);
    }
    if (f.contains("best_frame") && f["best_frame"].is_object()) {
      if (!f["best_frame"].contains("match")) throw InputError(source, where + ".best_frame", "has no \"match\"");
      p.best_frame = ref(f["best_frame"]["match"], where + ".best_frame");
      for (const Json& o : f["best_frame"].value("other_cameras", Json::array()))
        p.best_frame_others.push_back(ref(o, where + ".best_frame.other_cameras"));
    } else {
      p.best_frame = p.match;
      p.best_frame_others = p.others;
    }
    for (const Json& a : f.value("alternates", Json::array())) p.alternates.push_back(ref(a, where + ".alternates"));
    // A run (sequence or hold) starts where the source does not continue the previous frame's.
    if (i > 0) {
      const SourceRef& prev = out.back().match;
      const bool continues = (prev.sequence_id == p.match.sequence_id && prev.camera == p.match.camera &&
                              (p.match.frame == prev.frame + 1 || p.match.frame == prev.frame));
      if (!continues) run_start = static_cast<int>(i);
    }
    p.run_start = run_start;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace vbc
