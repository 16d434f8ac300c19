#include "vbc/retrieval/plan.h"

#include <fmt/format.h>

namespace vbc {

std::string PlanRef::Label() const {
  return fmt::format("{} {}", sequence.empty() ? fmt::format("seq{}", sequence_id) : sequence,
                     camera.empty() ? fmt::format("cam{}", camera_index) : camera);
}

std::string PlanRef::LabelWithFrame() const { return fmt::format("{} frame {}", Label(), frame); }

int Plan::NumSequenceFrames() const {
  int n = 0;
  for (const PlanTargetFrame& f : frames) n += f.sequence_to_sequence;
  return n;
}

int Plan::NumHolds() const {
  int n = 0;
  for (const PlanTargetFrame& f : frames) n += !f.sequence_to_sequence && f.hold_start == f.target;
  return n;
}

}  // namespace vbc
