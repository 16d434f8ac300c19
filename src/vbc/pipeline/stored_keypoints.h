// 2D keypoints kept in the database (`vbc db import --keypoints DIR`): the OpenPose-style folder
// (tracking/keypoints_io.h) copied as it is to DB/keypoints/<sequence>/, after checking that it
// has a file for every imported frame of every camera that has a subfolder and names no camera
// the calibration lacks. `vbc actor fit` and `vbc track` use it when no --keypoints is given.
#pragma once

#include <filesystem>
#include <string>

namespace vbc {

class Database;
struct SequenceInfo;

// Checks `keypoints_dir` against sequence `sequence` of the database in `database_folder`
// (frames first_frame .. first_frame + n - 1 of the source, first_frame from the import's
// provenance) and copies it in (replacing an earlier copy; built beside and renamed). InputError
// naming the folder, the camera and the missing frames.
void StoreKeypoints(const std::filesystem::path& keypoints_dir, const std::string& sequence,
                    const std::filesystem::path& database_folder);

// The frame of the imported take that sequence `sequence`'s frame 0 is (keypoint and marker files
// number the take's frames): the import's first_frame, from the sequence's provenance (or, for
// databases imported before sequences kept it, the database's); 0 when not imported.
int ImportFirstFrame(const Database& db, const SequenceInfo& sequence);

// DB/keypoints/<sequence> when the database keeps keypoints for it, else empty.
std::filesystem::path StoredKeypoints(const std::filesystem::path& database_folder, const std::string& sequence);

}  // namespace vbc
