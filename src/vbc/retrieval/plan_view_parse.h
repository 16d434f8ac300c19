// Parsing of a plan's Json for the plan viewer (plan_view.h): the entries it shows, with
// InputErrors naming the entry. Internal to plan_view.cc.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "vbc/util/json_io.h"

namespace vbc::plan_view_internal {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// REF of plan_io.h: a database frame seen from one camera. Names fall back to the ids.
struct SourceRef {
  bool valid = false;
  int sequence_id = -1, camera_index = -1, frame = -1;
  std::string sequence, camera;

  std::pair<int, int> key() const { return {sequence_id, camera_index}; }
  std::string Label() const { return sequence + " " + camera; }
  std::string LabelWithFrame() const {
    return fmt::format("{} {} frame {}", sequence, camera, frame);
  }
};

struct FrameEntry {
  bool seq_to_seq = false;
  int sequence = -1, hold_start = -1;
  SourceRef match;
  int rank = 0;
  double v = kNaN, d = kNaN;
  SourceRef head;
  double head_v = kNaN;
  int transition = -1;
  SourceRef partner;
  double partner_weight = 0;
};

struct SequenceEntry {
  int index = 0, first = 0, last = 0;
  SourceRef source;  // frame unused
  int db_first = -1, db_last = -1;
  double lambda = kNaN, e_dis = kNaN, mean_rank = kNaN;
};

struct TransitionEntry {
  int index = 0, from = -1, to = -1, at = 0, begin = 0, end = 0;
};

struct ParsedPlan {
  std::string database, query;
  std::vector<FrameEntry> frames;
  std::vector<SequenceEntry> sequences;
  std::vector<TransitionEntry> transitions;
  double ms_per_frame = kNaN;
  Json stage_ms;
  int seq_frames = 0, holds = 0;
  int num_frames() const { return static_cast<int>(frames.size()); }
  int f2s_frames() const { return num_frames() - seq_frames; }
};

// The entries of a plan; throws InputError naming the entry that is malformed.
ParsedPlan ParsePlan(const Json& plan);

}  // namespace vbc::plan_view_internal
