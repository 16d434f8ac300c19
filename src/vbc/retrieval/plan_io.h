// plan.json: a Plan (plan.h) as a file, the one reader and writer of plans.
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
//                best rank first; absent in plans written before them),
//                "query_visible_facets"}]}
//   REF = "db_sequence" (name), "db_sequence_id", "frame", "camera" (name), "camera_index".
//
// The summary's counts are written from the plan's entries; on reading, summary.frames must
// equal the number of frame entries. Keys a reader does not know are ignored (a newer vbc of the
// same version may add some).
#pragma once

#include <filesystem>
#include <string>

#include "vbc/retrieval/plan.h"
#include "vbc/util/json_io.h"

namespace vbc {

// Reads and checks a plan file: format, version, every entry's fields, types and ranges, and that
// indices between entries agree (a frame's sequence, a sequence's target range). InputError naming
// the file and the entry. Whether the sources exist is the database's question (synthesis asks).
Plan ReadPlan(const std::filesystem::path& path);

// The same for JSON already read; `source` names it in errors.
Plan PlanFromJson(const Json& json, const std::string& source);

// plan.json's content.
Json PlanToJson(const Plan& plan);

// Writes plan.json atomically.
void WritePlan(const std::filesystem::path& path, const Plan& plan);

}  // namespace vbc
