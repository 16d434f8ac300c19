// `vbc db import` as a user runs it: one take, or a whole capture in one folder (DESIGN.md §10
// item 2). When --images holds one subfolder per take (TAKES/<take>/<camera>/ or <camera>.mp4)
// rather than the cameras' sources, every take is imported as the sequence of its folder's name,
// in name order, with its masks and keypoints from the same-named subfolders of --masks and
// --keypoints (those without one get none); clean plates (--background) are the capture's, one
// set for all takes. A take the database already holds complete is passed over, so a killed
// import of a capture is finished by running it again.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/database/capture_import.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct ImportTakesSummary {
  std::vector<ImportSummary> imported;  // in the order imported
  std::vector<std::string> skipped;     // takes the database held complete already
  std::vector<std::string> keypoints;   // per imported take: the kept keypoints' folder ("" = none)
  // One take: its ImportSummary's JSON (and "keypoints"); a capture: {"takes": [...], "skipped": [...]}.
  Json ToJson() const;
};

// Imports `options` into `out_db` (ImportCapture per take), then keeps each take's keypoints
// (`keypoints_dir`, empty = none; StoreKeypoints). InputError naming the take when one fails; the
// takes before it stay imported.
ImportTakesSummary ImportTakes(const ImportOptions& options, const std::filesystem::path& keypoints_dir,
                               const std::filesystem::path& out_db);

}  // namespace vbc
