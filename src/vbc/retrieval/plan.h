// A retrieval plan: what retrieval chose per target frame (paper §5), as synthesis, `vbc plan
// show`, the report and the Python module read it. plan.json is its file (plan_io.h, the format in
// docs/formats.md). A field that a file may leave out is an std::optional here, so that a plan
// read and written again keeps what it had.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

inline constexpr int kPlanFormatVersion = 1;

// A database frame seen from one camera (REF in docs/formats.md). `frame` is -1 where the plan
// names a sequence and camera only (a chosen sequence's source).
struct PlanRef {
  int sequence_id = -1, frame = -1, camera_index = -1;
  std::string sequence, camera;  // names; empty when the file has none

  std::pair<int, int> key() const { return {sequence_id, camera_index}; }
  // "walk_dir000 cam02", with the ids standing in for names the file lacks.
  std::string Label() const;
  std::string LabelWithFrame() const;  // "walk_dir000 cam02 frame 120"
};

// A source with retrieval's scores for the target frame: its rank among the frame's candidates
// (0 = not among them), the visibility score V and the distance D.
struct PlanCandidate {
  PlanRef ref;
  std::optional<int> rank, v;
  std::optional<float> d;
};

// A chosen sequence-to-sequence match: target frames [target_first, target_last] from one
// database sequence and camera, from db_first_frame on.
struct PlanSequence {
  int index = 0, target_first = 0, target_last = 0;
  PlanRef source;
  std::optional<int> db_first_frame, db_last_frame;
  std::optional<double> lambda, log_lambda, e_dis, mean_rank, alpha_dis;
  int length() const { return target_last - target_first + 1; }
};

// A transition between two sequences (or a sequence and a frame-to-sequence hold, -1) at target
// frame `at`, blended over [window_begin, window_end).
struct PlanTransition {
  int index = 0, from = -1, to = -1, at = 0, window_begin = 0, window_end = 0;
  std::optional<int> from_hold, to_hold;  // first target frame of a hold side
};

// The head's source for a target frame (§6's head handling).
struct PlanHead {
  PlanRef ref;
  std::optional<int> v, query_face_facets, hold_start;
};

// A target frame inside a transition window: the partner source blended with the match.
struct PlanBlend {
  int transition = 0;
  PlanRef partner;
  std::optional<float> partner_weight;  // in [0, 1]; the match has 1 - partner_weight
};

// The best-frame baseline's source: the frame's best candidate and its other cameras.
struct PlanBestFrame {
  PlanCandidate match;
  std::vector<PlanRef> other_cameras;
};

struct PlanTargetFrame {
  int target = 0;
  bool sequence_to_sequence = false;  // else frame-to-sequence
  std::optional<int> sequence;        // index into Plan::sequences
  std::optional<int> hold_start;      // frame-to-sequence: the first target frame of its hold
  PlanCandidate match;
  std::vector<PlanRef> other_cameras;  // the match's database frame, nearest camera first
  std::optional<PlanHead> head;
  std::optional<PlanBlend> transition;
  std::optional<PlanBestFrame> best_frame;
  std::vector<PlanCandidate> alternates;  // other database frames' best candidates, best first
  std::optional<int> query_visible_facets;
};

// Retrieval's distance normalizers (n_skel, n_cam, sigma_j per canonical joint).
struct PlanNormalizers {
  double n_skel = 1, n_cam = 1;
  std::vector<float> sigma_m;
};

// What retrieval measured of its own run. The counts of summary.json (frames, sequences, ...)
// are not kept: they follow from the plan (Plan::NumSequenceFrames etc.).
struct PlanRunInfo {
  std::optional<double> ms_per_frame;  // candidates + matching, per target frame
  Json stage_ms = Json::object();      // stage -> milliseconds
  std::optional<int> threads, database_frame_views, database_frames;
  std::optional<bool> camera_path_held;
};

struct Plan {
  int version = kPlanFormatVersion;
  std::string database, query, actor;  // as written (absolute when vbc wrote them)
  Json options;                        // RetrievalOptions::ToJson(); null when absent
  std::optional<PlanNormalizers> normalizers;
  PlanRunInfo run;
  std::vector<PlanSequence> sequences;
  std::vector<PlanTransition> transitions;
  std::vector<PlanTargetFrame> frames;

  int num_frames() const { return static_cast<int>(frames.size()); }
  int NumSequenceFrames() const;  // sequence-to-sequence target frames
  int NumFrameToSequenceFrames() const { return num_frames() - NumSequenceFrames(); }
  int NumHolds() const;           // frame-to-sequence holds
};

}  // namespace vbc
