// What a database holds (vbc db info) and whether it is whole (vbc db verify).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vbc/database/catalog.h"
#include "vbc/util/json_io.h"

namespace vbc {

// Summary of a database as JSON:
//   {"path", "format_version", "cameras" (count), "camera_names", "camera_size" ([w, h] of the
//    first camera), "sequences" (count), "complete_sequences", "frames" (stored frames),
//    "frame_views", "images" (colour images = frame-views), "tracked", "true_poses" (bool),
//    "num_facets", "image_format", "actor", "skeleton_joints", "provenance",
//    "sequence_list": [{"id", "name", "motion_source", "direction_deg", "fps", "num_frames",
//                       "frames_stored", "complete"}]}
Json DatabaseInfoJson(const Database& database);
// The same as a few human-readable lines.
std::string DatabaseInfoText(const Database& database);

struct VerifyOptions {
  // Decode every image and mask (slow for big databases); false checks presence only.
  bool decode_images = true;
  // Stop listing after this many problems (the count stays exact); >= 1.
  int max_problems = 1000;
};

struct VerifyProblem {
  std::string file;  // the file or catalog row at fault
  std::string what;  // what is wrong
};

struct VerifyReport {
  std::vector<VerifyProblem> problems;
  int64_t num_problems = 0;  // may exceed problems.size() (max_problems)
  int64_t files_checked = 0;
  int64_t frame_views_checked = 0;
  bool ok() const { return num_problems == 0; }
  Json ToJson() const;
  std::string ToText() const;
};

// Checks a database folder: the catalog opens (format version), every referenced image and mask is
// present and decodable with its camera's size, counts are consistent (each stored frame has one
// view per camera; complete sequences have all their frames), blob sizes match the schema
// (joints, poses, visibility bitsets of num_facets bits), stored values are finite, every row's
// reference names a row (Database::DanglingRows, every table), no sequence is incomplete (an
// interrupted capture or import), every file under images/, masks/ and videos/ is one the catalog
// lists, and actor.glb is present with the catalog's SHA-256 (when it records one). Never
// throws on a broken database: every problem is listed.
VerifyReport VerifyDatabase(const std::filesystem::path& folder,
                            const VerifyOptions& options = VerifyOptions());

}  // namespace vbc
