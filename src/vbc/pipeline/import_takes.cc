#include "vbc/pipeline/import_takes.h"

#include <fmt/format.h>

#include "vbc/database/catalog.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

Json ImportTakesSummary::ToJson() const {
  const auto take_json = [&](size_t i) {
    Json j = imported[i].ToJson();
    if (!keypoints[i].empty()) j["keypoints"] = keypoints[i];
    return j;
  };
  if (imported.size() == 1 && skipped.empty()) return take_json(0);
  Json takes = Json::array();
  for (size_t i = 0; i < imported.size(); ++i) takes.push_back(take_json(i));
  return {{"takes", takes}, {"skipped", skipped}};
}

namespace {

// Keeps `keypoints_dir` for `sequence` (StoreKeypoints), naming what was imported when it fails.
std::string KeepKeypoints(const fs::path& keypoints_dir, const std::string& sequence, const fs::path& out_db) {
  if (keypoints_dir.empty()) return "";
  try {
    StoreKeypoints(keypoints_dir, sequence, out_db);
  } catch (const InputError& e) {
    throw InputError(out_db.string(), "--keypoints",
                     fmt::format("the images of '{}' were imported, its keypoints were not: {}", sequence, e.what()));
  }
  return StoredKeypoints(out_db, sequence).string();
}

// Whether the database in `out_db` holds sequence `name` complete.
bool HoldsComplete(const fs::path& out_db, const std::string& name) {
  if (!fs::exists(out_db / "catalog.sqlite")) return false;
  const Database db = Database::Open(out_db, /*read_only=*/true);
  const std::optional<int> id = db.FindSequence(name);
  return id && db.Sequence(*id).complete;
}

}  // namespace

ImportTakesSummary ImportTakes(const ImportOptions& options, const fs::path& keypoints_dir, const fs::path& out_db) {
  options.Check();
  ImportTakesSummary summary;
  std::vector<std::string> names;
  for (const Camera& c : ReadAnyCalibration(options.calibration)) names.push_back(c.name);
  const std::vector<std::string> takes = options.videos.empty() ? FindTakes(options.images, names) : std::vector<std::string>{};
  if (takes.empty()) {
    summary.imported.push_back(ImportCapture(options, out_db));
    summary.keypoints.push_back(KeepKeypoints(keypoints_dir, options.sequence, out_db));
    return summary;
  }
  if (options.sequence != ImportOptions{}.sequence)
    throw InputError(options.images.string(), "--sequence",
                     fmt::format("names one take, but the folder holds {} ({}), each named by its subfolder", takes.size(), fmt::join(takes, ", ")));
  if (options.first_frame != 0 || options.num_frames >= 0)
    throw InputError(options.images.string(), "--first-frame/--num-frames",
                     fmt::format("choose the frames of one take; the folder holds {} takes", takes.size()));
  VBC_LOG_INFO("{}: {} takes: {}", options.images.string(), takes.size(), fmt::join(takes, ", "));
  for (const std::string& take : takes) {
    if (HoldsComplete(out_db, take)) {
      VBC_LOG_INFO("take '{}': already in {}, passed over", take, out_db.string());
      summary.skipped.push_back(take);
      continue;
    }
    ImportOptions one = options;
    one.sequence = take;
    one.images = options.images / take;
    one.masks = options.masks.empty() || !fs::is_directory(options.masks / take) ? fs::path() : options.masks / take;
    if (!options.masks.empty() && one.masks.empty()) VBC_LOG_WARN("take '{}': no masks folder {}", take, (options.masks / take).string());
    const fs::path take_keypoints = keypoints_dir.empty() || !fs::is_directory(keypoints_dir / take) ? fs::path() : keypoints_dir / take;
    if (!keypoints_dir.empty() && take_keypoints.empty()) VBC_LOG_WARN("take '{}': no keypoints folder {}", take, (keypoints_dir / take).string());
    try {
      summary.imported.push_back(ImportCapture(one, out_db));
    } catch (const InputError& e) {
      throw InputError(one.images.string(), fmt::format("take '{}'", take),
                       fmt::format("{} (the {} take(s) before it are imported)", e.what(), summary.imported.size()));
    }
    summary.keypoints.push_back(KeepKeypoints(take_keypoints, take, out_db));
  }
  return summary;
}

}  // namespace vbc
