// What synthesis needs of a retrieval plan (plan.h, docs/formats.md): per target frame the
// database frame-views it is made from.
#pragma once

#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "vbc/database/catalog.h"
#include "vbc/retrieval/plan.h"

namespace vbc {

// A database frame-view named by a plan.
struct SourceRef {
  int sequence_id = -1, frame = -1, camera = -1;
  bool operator==(const SourceRef& o) const {
    return sequence_id == o.sequence_id && frame == o.frame && camera == o.camera;
  }
  bool operator<(const SourceRef& o) const {
    return std::tie(sequence_id, frame, camera) < std::tie(o.sequence_id, o.frame, o.camera);
  }
};

// What synthesis needs of one plan frame.
struct PlanFrame {
  int target = 0;
  bool sequence_to_sequence = false;
  int run_start = 0;                 // first target frame of this frame's sequence or hold
  SourceRef match;
  std::vector<SourceRef> others;     // other cameras of the match's frame, nearest first
  std::optional<SourceRef> head;
  std::optional<SourceRef> partner;  // transition window
  double partner_weight = 0;
  SourceRef best_frame;
  std::vector<SourceRef> best_frame_others;
  std::vector<SourceRef> alternates;  // other database frames' best candidates, best first
};

// The frames of a plan as synthesis uses them; InputError naming `source` and the entry for a
// source that is not in `database` (unknown sequence, frame or camera, another camera name).
std::vector<PlanFrame> ParsePlanFrames(const Plan& plan, const Database& database,
                                       const std::string& source);

}  // namespace vbc
