// plan.json: the result of retrieval, read by synthesis, `vbc plan show` and the report.
//
//   {"format": "vbc-plan", "version": 1,
//    "database": "/abs/db", "query": "/abs/query.json", "actor": "/abs/actor.glb",
//    "options": {RetrievalOptions::ToJson()},
//    "normalizers": {"n_skel": .., "n_cam": .., "sigma_m": [16 x sigma_j]},
//    "summary": {"frames", "seq_to_seq_frames", "frame_to_seq_frames", "sequences", "transitions",
//                "holds" (frame-to-sequence holds), "frame_to_seq_per_seq_to_seq" (the paper's
//                ratio, e.g. 1:2.39 -> 0.418; null when no sequence matched), "ms_per_frame"
//                (candidates + matching, per target frame), "stage_ms" {..}, "threads",
//                "database_frame_views", "database_frames", "camera_path_held"},
//    "sequences": [{"index", "target_first", "target_last", "length", "lambda", "log_lambda",
//                   "e_dis", "mean_rank", "alpha_dis", "db_sequence", "db_sequence_id",
//                   "camera", "camera_index", "db_first_frame", "db_last_frame"}],
//    "transitions": [{"index", "from", "to" (sequence indices, -1 for a frame-to-sequence hold),
//                     "from_hold", "to_hold" (first target frame of a hold side, else null),
//                     "at", "window": [begin, end)}],
//    "frames": [{"target", "how": "sequence_to_sequence" | "frame_to_sequence",
//                "sequence" (index into sequences, or null), "hold_start" (frame-to-sequence: the
//                first target frame of its hold, else null),
//                "match": {REF, "rank" (0 = not among the frame's candidates), "V", "D"},
//                "other_cameras": [REF...]  (same database frame, nearest camera first),
//                "head": {REF, "V" (face facets), "query_face_facets", "hold_start"},
//                "transition": null | {"index", "partner": REF, "partner_weight"},
//                "best_frame": {"match": {REF, "rank", "V"}, "other_cameras": [REF...]},
//                "alternates": [{REF, "rank", "V", "D"}...] (other database frames' best candidates,
//                best rank first; absent in plans written before them)}]}
//   REF = "db_sequence" (name), "db_sequence_id", "frame", "camera" (name), "camera_index".
#pragma once

#include <filesystem>
#include <string>

#include "vbc/retrieval/retrieval.h"
#include "vbc/util/json_io.h"

namespace vbc {

inline constexpr int kPlanFormatVersion = 1;

struct PlanContext {
  std::filesystem::path database, query, actor;
  bool camera_path_held = false;
  int threads = 0;
  Json stage_ms = Json::object();  // stage -> milliseconds
  double ms_per_frame = 0;
};

Json PlanToJson(const RetrievalOptions& options, const RetrievalDatabase& db,
                const QueryFeatures& query, const std::vector<std::vector<Candidate>>& candidates,
                const RetrievalPlan& plan, const PlanContext& context);

// Reads and checks a plan file (format, version, one entry per frame). InputError naming the file.
Json ReadPlanJson(const std::filesystem::path& path);

}  // namespace vbc
