// `vbc db info|verify|import|merge|segment|export|poses|overlay|check-tracking` and `vbc track`:
// what each command does with its parsed options (main.cc declares the options; CLI11 stays there).
#pragma once

#include <string>

#include "vbc/database/capture_import.h"
#include "vbc/database/db_export.h"
#include "vbc/database/db_merge.h"
#include "vbc/pipeline/pose_export.h"
#include "vbc/pipeline/segment_database.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/pipeline/tracking_check.h"
#include "vbc/pipeline/tracking_overlay.h"

namespace vbc {

struct DbInfoArgs {
  std::string database;
  bool json = false;
};
int DbInfoCommand(const DbInfoArgs& args);

struct DbVerifyArgs {
  std::string database;
  bool presence_only = false;  // --presence-only: files exist, not decoded
  bool json = false;
};
// Exits 1 when the report finds a problem.
int DbVerifyCommand(const DbVerifyArgs& args);

struct DbImportArgs {
  ImportOptions capture;             // calibration, images, masks, plates, frames, ...
  std::string keypoints;             // --keypoints folder
  std::string image_format = "png";  // --format
  std::string output;                // -o: the database folder
};
int DbImportCommand(const DbImportArgs& args);

struct DbMergeArgs {
  std::string database;
  MergeOptions merge;
  bool json = false;
};
int DbMergeCommand(const DbMergeArgs& args);

struct DbSegmentArgs {
  std::string database;
  SegmentDatabaseOptions segment;
  std::string prior = "auto";  // --prior: auto, on, off
  std::string shard;           // --shard I/N
  bool json = false;
};
int DbSegmentCommand(const DbSegmentArgs& args);

struct DbExportArgs {
  std::string database;
  ExportOptions export_options;
  std::string output;  // -o: a folder that does not exist yet
};
int DbExportCommand(const DbExportArgs& args);

struct DbPosesArgs {
  std::string database;
  PoseExportOptions pose_export;  // sequence, actor
  std::string which = "tracked";  // --which: tracked or true
  std::string output;             // -o: .json or .bvh
};
int DbPosesCommand(const DbPosesArgs& args);

struct DbOverlayArgs {
  std::string database;
  OverlayOptions overlay;  // sequence, tile height, true pose, full frame
  std::string frames;      // --frames a:b:step
  std::string output;      // -o: the folder of PNGs
};
int DbOverlayCommand(const DbOverlayArgs& args);

struct DbCheckTrackingArgs {
  std::string database;
  TrackingCheckOptions check;
  bool json = false;
};
int DbCheckTrackingCommand(const DbCheckTrackingArgs& args);

struct TrackArgs {
  std::string database;  // --db
  TrackDatabaseOptions track;
  std::string shard;    // --shard I/N
  bool errors = false;  // --errors: joint errors against the true poses afterwards
  bool json = false;
};
int TrackCommand(const TrackArgs& args);

}  // namespace vbc
