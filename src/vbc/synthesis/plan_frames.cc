#include "vbc/synthesis/plan_frames.h"

#include <map>
#include <string>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

// Checks a plan's source against the database: its sequence, frame and camera exist, and the
// camera's name (when the plan has one) is the database's.
class SourceChecker {
 public:
  SourceChecker(const Database& database, std::string source) : database_(database), source_(std::move(source)) {
    for (const SequenceInfo& s : database.Sequences()) frames_of_sequence_[s.id] = s.num_frames;
  }

  SourceRef operator()(const PlanRef& ref, const std::string& where) const {
    const auto it = frames_of_sequence_.find(ref.sequence_id);
    if (it == frames_of_sequence_.end())
      throw InputError(source_, where,
                       fmt::format("database sequence id {} is not in {} (a plan of another database?)",
                                   ref.sequence_id, database_.folder().string()));
    const int cameras = database_.NumCameras();
    if (ref.frame < 0 || ref.frame >= it->second || ref.camera_index < 0 || ref.camera_index >= cameras)
      throw InputError(source_, where,
                       fmt::format("frame {} camera {} is outside the database ({} frames, {} cameras)", ref.frame,
                                   ref.camera_index, it->second, cameras));
    const std::string& name = database_.Cameras()[ref.camera_index].name;
    if (!ref.camera.empty() && ref.camera != name)
      throw InputError(source_, where,
                       fmt::format("camera '{}' is '{}' in the database (a plan of another database?)", ref.camera,
                                   name));
    return {ref.sequence_id, ref.frame, ref.camera_index};
  }
  std::vector<SourceRef> operator()(const std::vector<PlanRef>& refs, const std::string& where) const {
    std::vector<SourceRef> out;
    for (size_t i = 0; i < refs.size(); ++i) out.push_back((*this)(refs[i], fmt::format("{}[{}]", where, i)));
    return out;
  }

 private:
  const Database& database_;
  std::string source_;
  std::map<int, int> frames_of_sequence_;
};

}  // namespace

std::vector<PlanFrame> ParsePlanFrames(const Plan& plan, const Database& database, const std::string& source) {
  const SourceChecker check(database, source);
  std::vector<PlanFrame> out;
  int run_start = 0;
  for (const PlanTargetFrame& f : plan.frames) {
    const std::string where = fmt::format("frames[{}]", f.target);
    PlanFrame p;
    p.target = f.target;
    p.sequence_to_sequence = f.sequence_to_sequence;
    p.match = check(f.match.ref, where + ".match");
    p.others = check(f.other_cameras, where + ".other_cameras");
    if (f.head) p.head = check(f.head->ref, where + ".head");
    if (f.transition) {
      p.partner = check(f.transition->partner, where + ".transition.partner");
      p.partner_weight = f.transition->partner_weight.value_or(0);
    }
    if (f.best_frame) {
      p.best_frame = check(f.best_frame->match.ref, where + ".best_frame");
      p.best_frame_others = check(f.best_frame->other_cameras, where + ".best_frame.other_cameras");
    } else {
      p.best_frame = p.match;
      p.best_frame_others = p.others;
    }
    for (size_t i = 0; i < f.alternates.size(); ++i)
      p.alternates.push_back(check(f.alternates[i].ref, fmt::format("{}.alternates[{}]", where, i)));
    // A run (sequence or hold) starts where the source does not continue the previous frame's.
    if (!out.empty()) {
      const SourceRef& prev = out.back().match;
      const bool continues = (prev.sequence_id == p.match.sequence_id && prev.camera == p.match.camera &&
                              (p.match.frame == prev.frame + 1 || p.match.frame == prev.frame));
      if (!continues) run_start = f.target;
    }
    p.run_start = run_start;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace vbc
