// `vbc db export`: a database written out as plain files in the layout studios and EasyMocap keep,
// which `vbc db import` reads back sequence by sequence, so a studio database can travel without
// vbc's catalog:
//   OUT/calibration/intri.yml, extri.yml     EasyMocap calibration (vbc's world, +Y up)
//   OUT/plates/<camera>.png                  clean plates, when the database has them
//   OUT/<sequence>/images/<camera>/000000.png (or .jpg as stored; decoded from mp4 to PNG)
//   OUT/<sequence>/masks/<camera>/000000.png
//   OUT/import.sh                            the `vbc db import` commands that read it back
// Poses are not exported here (`vbc db poses`). The export is built in OUT.partial beside OUT and
// renamed onto it when complete; OUT must not exist yet (or be an empty folder).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/util/json_io.h"

namespace vbc {

struct ExportOptions {
  std::vector<std::string> sequences;  // names; empty = all
  bool quiet = false;                  // no progress bar
};

struct ExportSummary {
  int sequences = 0;
  int64_t images = 0, masks = 0;
  int plates = 0;
  Json ToJson() const;
};

ExportSummary ExportDatabase(const ExportOptions& options, const std::filesystem::path& database,
                             const std::filesystem::path& output);

}  // namespace vbc
