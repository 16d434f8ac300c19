#include "vbc/pipeline/stored_keypoints.h"

#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/tracking/keypoints_io.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

fs::path Folder(const fs::path& database_folder, const std::string& sequence) {
  return database_folder / "keypoints" / sequence;
}

}  // namespace

int ImportFirstFrame(const Database& db, const SequenceInfo& sequence) {
  const Json provenance = sequence.provenance.contains("import") ? sequence.provenance["import"]
                                                                 : db.provenance().value("import", Json::object());
  return provenance.contains("first_frame") ? provenance["first_frame"].get<int>() : 0;
}

void StoreKeypoints(const fs::path& keypoints_dir, const std::string& sequence, const fs::path& database_folder) {
  const Database db = Database::Open(database_folder, /*read_only=*/true);
  const std::optional<int> id = db.FindSequence(sequence);
  if (!id) throw InputError(database_folder.string(), "", fmt::format("no sequence '{}'", sequence));
  const SequenceInfo info = db.Sequence(*id);
  const int first_frame = ImportFirstFrame(db, info);
  std::vector<std::string> names;
  for (const Camera& c : db.Cameras()) names.push_back(c.name);
  const KeypointFrames read = ReadKeypointFolder(keypoints_dir, names, KeypointModel::kAuto);
  int cameras_with_files = 0;
  for (size_t c = 0; c < names.size(); ++c) {
    if (read.folders[c].empty()) continue;
    ++cameras_with_files;
    std::vector<int> missing;
    for (int f = 0; f < info.num_frames; ++f)
      if (!read.frames[c].count(first_frame + f)) missing.push_back(f);
    if (!missing.empty())
      throw InputError(read.folders[c].string(), fmt::format("camera '{}'", names[c]),
                       fmt::format("keypoint files for {} of the {} frames of '{}' (missing: frame {}{}; source frames from {})",
                                   info.num_frames - static_cast<int>(missing.size()), info.num_frames, sequence,
                                   missing.front(), missing.size() > 1 ? fmt::format(" .. {}", missing.back()) : "", first_frame));
  }
  if (cameras_with_files == 0) throw InputError(keypoints_dir.string(), "", "no subfolder matches a camera of the database");
  // Copy beside, then rename into place.
  const fs::path target = Folder(database_folder, sequence);
  const fs::path partial = target.parent_path() / ("." + sequence + ".partial");
  std::error_code ec;
  fs::remove_all(partial, ec);
  CreateFolder(partial);
  for (size_t c = 0; c < names.size(); ++c) {
    if (read.folders[c].empty()) continue;
    fs::copy(read.folders[c], partial / read.folders[c].filename(), fs::copy_options::recursive, ec);
    if (ec) throw InputError(read.folders[c].string(), "", "cannot copy into the database: " + ec.message());
  }
  fs::remove_all(target, ec);
  fs::rename(partial, target, ec);
  if (ec) throw InputError(target.string(), "", "cannot rename the keypoints into place: " + ec.message());
}

fs::path StoredKeypoints(const fs::path& database_folder, const std::string& sequence) {
  if (sequence.empty()) return {};
  const fs::path folder = Folder(database_folder, sequence);
  std::error_code ec;
  return fs::is_directory(folder, ec) ? folder : fs::path();
}

}  // namespace vbc
