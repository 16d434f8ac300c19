#include "vbc/database/capture_import.h"

#include <fmt/format.h>

#include <algorithm>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/camera/world_axes.h"
#include "vbc/camera/qualisys_io.h"
#include "vbc/database/catalog.h"
#include "vbc/database/import_sources.h"
#include "vbc/database/plate_files.h"
#include "vbc/util/exception.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// The rotation that puts the calibration's up onto +Y (applied to `cameras`), with a note.
Mat3d TurnWorldUp(const ImportOptions& options, std::vector<Camera>* cameras, std::vector<std::string>* notes) {
  if (options.world_up == "keep") return Mat3d::Identity();
  std::string axis = options.world_up;
  Vec3d up;
  if (axis == "auto") {
    const UpAxisEstimate estimate = DetectUpAxis(*cameras);
    if (estimate.agreement < 0.5) {
      notes->push_back(fmt::format("the cameras' image-up directions disagree (agreement {:.2f}): world axes "
                                   "kept as the calibration's; give the up axis (--world-up) if it is not +Y",
                                   estimate.agreement));
      return Mat3d::Identity();
    }
    axis = estimate.axis;
    up = estimate.mean_up.normalized();
    // Snap to the axis: a lab's calibration is levelled with its floor, the cameras are not.
    up = AxisFromName(axis, "detected up axis");
  } else {
    up = AxisFromName(axis, "--world-up");
  }
  if (axis == "+y") return Mat3d::Identity();
  const Mat3d r = YUpFromWorld(up);
  RotateWorld(r, cameras);
  notes->push_back(fmt::format("world turned {} up onto vbc's +Y ({})", axis,
                               options.world_up == "auto" ? "detected from the cameras" : "given"));
  return r;
}

std::vector<double> RowMajor(const Mat3d& m) {
  std::vector<double> v;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) v.push_back(m(i, j));
  return v;
}

}  // namespace

void ImportOptions::Check() const {
  if (calibration.empty()) throw InputError("import options: calibration is empty");
  if (images.empty() && videos.empty())
    throw InputError("import options: give an images folder or per-camera videos");
  if (first_frame < 0) throw InputError(fmt::format("import options: first_frame = {} < 0", first_frame));
  if (num_frames == 0 || num_frames < -1)
    throw InputError(fmt::format("import options: num_frames = {}: must be >= 1 or -1 (all)", num_frames));
  if (fps < 0) throw InputError(fmt::format("import options: fps = {} < 0", fps));
  if (size_tolerance_px < 0) throw InputError("import options: size_tolerance_px < 0");
  CheckStorageName(sequence, "sequence");
  if (world_up != "auto" && world_up != "keep") AxisFromName(world_up, "import options: world_up");
  store.Check();
}

Json ImportSummary::ToJson() const {
  return Json{{"sequence", sequence},      {"cameras", num_cameras}, {"frames", num_frames},
              {"images", images_written}, {"fps", fps},             {"notes", notes}};
}

std::vector<Camera> ReadAnyCalibration(const fs::path& path) {
  const std::string name = ToLower(path.filename().string());
  const std::string ext = ToLower(path.extension().string());
  if (ext == ".qca" || (name.size() > 8 && name.substr(name.size() - 8) == ".qca.txt"))
    return ReadQualisysCalibration(path);
  return ReadCameras(path);
}

ImportSummary ImportCapture(const ImportOptions& options, const fs::path& out_db) {
  options.Check();
  std::vector<Camera> cameras = ReadAnyCalibration(options.calibration);
  ImportSummary summary;
  const Mat3d world_from_calibration = TurnWorldUp(options, &cameras, &summary.notes);
  for (const auto& [camera, path] : options.videos) {
    if (std::none_of(cameras.begin(), cameras.end(),
                     [&](const Camera& c) { return c.name == camera; }))
      throw InputError(path.string(), fmt::format("camera '{}'", camera),
                       fmt::format("not a camera of the calibration {}", options.calibration.string()));
  }
  summary.sequence = options.sequence;
  std::vector<FrameSource> sources;
  for (Camera& camera : cameras) {
    sources.emplace_back(camera.name, FindSource(options.videos, options.images, camera.name));
    const FrameSource& s = sources.back();
    const cv::Size size = s.size();
    if (size.width != camera.width || size.height != camera.height) {
      const int dw = camera.width - size.width, dh = camera.height - size.height;
      if (dw < 0 || dh < 0 || dw > options.size_tolerance_px || dh > options.size_tolerance_px)
        throw InputError(s.path().string(), fmt::format("camera '{}'", camera.name),
                         fmt::format("images are {}x{} but the calibration says {}x{}{}", size.width,
                                     size.height, camera.width, camera.height,
                                     dw >= 0 && dh >= 0
                                         ? fmt::format(" (set a size tolerance >= {} to accept a "
                                                       "right/bottom crop)", std::max(dw, dh))
                                         : ""));
      summary.notes.push_back(fmt::format(
          "camera '{}': images are {}x{}, calibration {}x{}: taken as cropped at the right/bottom "
          "(intrinsics kept)", camera.name, size.width, size.height, camera.width, camera.height));
      camera.width = size.width;
      camera.height = size.height;
    }
  }
  int available = 0;
  double fps = options.fps;
  for (const FrameSource& s : sources) {
    available = std::max(available, s.count());
    if (fps <= 0 && s.is_video() && s.fps() > 0) fps = s.fps();
  }
  if (fps <= 0) fps = 25;
  const int num_frames = options.num_frames > 0 ? options.num_frames : available - options.first_frame;
  if (num_frames <= 0)
    throw InputError(options.images.string(), "",
                     fmt::format("no frames from first_frame {} ({} available)", options.first_frame,
                                 available));

  DatabaseCreateOptions create;
  create.cameras = cameras;
  create.actor_name = options.actor_name;
  create.tracked = false;
  create.num_facets = 0;
  create.images = options.store;
  create.provenance = Json{{"import", {{"calibration", options.calibration.string()},
                                       {"images", options.images.string()},
                                       {"first_frame", options.first_frame},
                                       {"masks", "all 255 (no segmentation)"},
                                       {"world_from_calibration", RowMajor(world_from_calibration)},
                                       {"notes", summary.notes}}}};
  std::string motion_source = "import:" + (options.images.empty() ? options.calibration.parent_path().string()
                                                                   : options.images.string());
  const bool existed = fs::exists(out_db / kCatalogFileName);
  try {
    Database db = Database::Create(out_db, create);
    SequenceInfo info;
    info.name = options.sequence;
    info.motion_source = motion_source;
    info.num_frames = num_frames;
    info.fps = fps;
    const int sequence_id = db.FindOrAddSequence(info);
    for (int f = 0; f < num_frames; ++f) {
      FrameInput input;
      input.frame = f;
      input.views.resize(cameras.size());
      for (size_t c = 0; c < cameras.size(); ++c) {
        cv::Mat image = sources[c].Read(options.first_frame + f);
        if (image.empty())
          throw InputError(sources[c].path().string(), fmt::format("camera '{}'", cameras[c].name),
                           fmt::format("missing frames: frame {} (source frame {}) is absent; the "
                                       "camera has {} frames",
                                       f, options.first_frame + f, sources[c].is_video() ? f : sources[c].count()));
        if (image.cols != cameras[c].width || image.rows != cameras[c].height)
          throw InputError(sources[c].path().string(), fmt::format("camera '{}'", cameras[c].name),
                           fmt::format("frame {} is {}x{}, expected {}x{}", options.first_frame + f,
                                       image.cols, image.rows, cameras[c].width, cameras[c].height));
        input.views[c].image = image;
        input.views[c].mask = cv::Mat(image.size(), CV_8UC1, cv::Scalar(255));
      }
      db.WriteFrame(sequence_id, input);
      summary.images_written += static_cast<int64_t>(cameras.size());
    }
    db.MarkSequenceComplete(sequence_id);
  } catch (...) {
    // Leave no half-imported database behind (only what this call created).
    if (!existed) {
      std::error_code ec;
      fs::remove(out_db / kCatalogFileName, ec);
      for (const char* suffix : {"-wal", "-shm", "-journal"})
        fs::remove(out_db / (std::string(kCatalogFileName) + suffix), ec);
    }
    throw;
  }
  summary.num_cameras = static_cast<int>(cameras.size());
  summary.num_frames = num_frames;
  summary.fps = fps;
  return summary;
}

}  // namespace vbc
