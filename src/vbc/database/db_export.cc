#include "vbc/database/db_export.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"

namespace vbc {
namespace fs = std::filesystem;

Json ExportSummary::ToJson() const {
  return Json{{"sequences", sequences}, {"images", images}, {"masks", masks}, {"plates", plates}};
}

namespace {

// A frame-view's image: the stored file copied as it is (PNG, JPEG), or decoded from the
// sequence's video into a PNG.
void ExportImage(const Database& db, const FrameViewRecord& view, const fs::path& folder) {
  const std::string name = fmt::format("{:06d}", view.frame);
  if (ImageStore::IsVideoRef(view.image_ref)) {
    const cv::Mat image = db.ReadImage(view.sequence_id, view.frame, view.camera);
    if (!cv::imwrite((folder / (name + ".png")).string(), image))
      throw InputError((folder / (name + ".png")).string(), "", "cannot write the image");
    return;
  }
  const fs::path source = db.folder() / view.image_ref;
  std::error_code ec;
  fs::copy_file(source, folder / (name + source.extension().string()), ec);
  if (ec) throw InputError(source.string(), "", "cannot copy into the export: " + ec.message());
}

}  // namespace

ExportSummary ExportDatabase(const ExportOptions& options, const fs::path& database, const fs::path& output) {
  const Database db = Database::Open(database, /*read_only=*/true);
  std::error_code ec;
  if (fs::exists(output, ec) && !(fs::is_directory(output, ec) && fs::is_empty(output, ec)))
    throw InputError(output.string(), "", "exists and is not empty: export into a new folder");
  std::vector<SequenceInfo> sequences;
  for (const SequenceInfo& s : db.Sequences()) {
    if (!options.sequences.empty() && std::find(options.sequences.begin(), options.sequences.end(), s.name) == options.sequences.end()) continue;
    if (!s.complete) throw InputError(database.string(), fmt::format("sequence '{}'", s.name), "is incomplete: finish its capture or import first");
    sequences.push_back(s);
  }
  for (const std::string& name : options.sequences) {
    if (std::none_of(sequences.begin(), sequences.end(), [&](const SequenceInfo& s) { return s.name == name; }))
      throw InputError(database.string(), "", fmt::format("--sequences: no sequence '{}'", name));
  }
  if (sequences.empty()) throw InputError(database.string(), "", "database has no sequences");

  const fs::path partial = output.parent_path() / (output.filename().string() + ".partial");
  fs::remove_all(partial, ec);
  CreateFolder(partial / "calibration");
  ExportSummary summary;
  const std::vector<Camera>& cameras = db.Cameras();
  WriteCamerasEasyMocap(cameras, partial / "calibration" / "intri.yml", partial / "calibration" / "extri.yml");
  for (int c = 0; c < db.NumCameras(); ++c) {
    const cv::Mat plate = db.ReadPlate(c);
    if (plate.empty()) continue;
    CreateFolder(partial / "plates");
    if (!cv::imwrite((partial / "plates" / (cameras[c].name + ".png")).string(), plate))
      throw InputError((partial / "plates").string(), "", "cannot write a plate");
    ++summary.plates;
  }

  int64_t total = 0;
  for (const SequenceInfo& s : sequences) total += s.num_frames;
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("export", total, progress_options);
  std::string script = "#!/bin/sh\n# Reads this export back into a vbc database: sh import.sh DB\nset -e\nD=$(dirname \"$0\")\n";
  for (const SequenceInfo& s : sequences) {
    for (const Camera& camera : cameras) {
      CreateFolder(partial / s.name / "images" / camera.name);
      CreateFolder(partial / s.name / "masks" / camera.name);
    }
    ParallelFor(s.num_frames, [&](int64_t frame) {
      for (int c = 0; c < db.NumCameras(); ++c) {
        const FrameViewRecord view = db.LoadFrameView(s.id, static_cast<int>(frame), c);
        ExportImage(db, view, partial / s.name / "images" / cameras[c].name);
        const fs::path mask = db.folder() / view.mask_ref;
        std::error_code copy_error;
        fs::copy_file(mask, partial / s.name / "masks" / cameras[c].name / mask.filename(), copy_error);
        if (copy_error) throw InputError(mask.string(), "", "cannot copy into the export: " + copy_error.message());
      }
      progress.Advance();
    });
    summary.images += static_cast<int64_t>(s.num_frames) * db.NumCameras();
    summary.masks += static_cast<int64_t>(s.num_frames) * db.NumCameras();
    script += fmt::format("vbc db import --calibration \"$D/calibration\" --images \"$D/{0}/images\" --masks \"$D/{0}/masks\"{1} "
                          "--sequence {0} --fps {2} -o \"$1\"\n",
                          s.name, summary.plates > 0 ? " --background \"$D/plates\"" : "", s.fps);
  }
  progress.Finish();
  WriteBytesAtomically(partial / "import.sh", script);
  summary.sequences = static_cast<int>(sequences.size());
  if (fs::exists(output, ec)) fs::remove(output, ec);  // the empty folder
  fs::rename(partial, output, ec);
  if (ec) throw InputError(output.string(), "", "cannot rename the finished export into place: " + ec.message());
  return summary;
}

}  // namespace vbc
