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

// Frame `f` of the import (source frame first + f) of one camera's source, of the camera's size.
cv::Mat ReadFrame(FrameSource* source, const Camera& camera, int first, int f) {
  cv::Mat image = source->Read(first + f);
  if (image.empty())
    throw InputError(source->path().string(), fmt::format("camera '{}'", camera.name),
                     fmt::format("missing frames: frame {} (source frame {}) is absent; the camera has {} frames", f,
                                 first + f, source->is_video() ? f : source->count()));
  if (image.cols != camera.width || image.rows != camera.height)
    throw InputError(source->path().string(), fmt::format("camera '{}'", camera.name),
                     fmt::format("frame {} is {}x{}, expected {}x{}", first + f, image.cols, image.rows, camera.width,
                                 camera.height));
  return image;
}

// What differs between two calibrations of a camera ("" when they agree to 1e-6).
std::string CalibrationDifference(const Camera& stored, const Camera& given) {
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-6 * std::max(1.0, std::max(std::abs(a), std::abs(b))); };
  if (stored.width != given.width || stored.height != given.height)
    return fmt::format("image size {}x{}, the database's {}x{}", given.width, given.height, stored.width, stored.height);
  if (!near(stored.fx, given.fx) || !near(stored.fy, given.fy) || !near(stored.cx, given.cx) || !near(stored.cy, given.cy))
    return fmt::format("intrinsics fx {} fy {} cx {} cy {}, the database's {} {} {} {}", given.fx, given.fy, given.cx,
                       given.cy, stored.fx, stored.fy, stored.cx, stored.cy);
  for (int i = 0; i < 5; ++i)
    if (!near(stored.dist[i], given.dist[i])) return fmt::format("distortion coefficient {} is {}, the database's {}", i, given.dist[i], stored.dist[i]);
  const Mat4d a = stored.cam_from_world.matrix(), b = given.cam_from_world.matrix();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      if (!near(a(i, j), b(i, j))) return "extrinsics (rotation or position)";
  return "";
}

// Refuses to add a sequence to a database whose calibration or image format is another, that is
// tracked, or that holds the sequence complete already.
void CheckCanAddTo(const fs::path& folder, const std::vector<Camera>& cameras, const std::string& sequence,
                   ImageFormat format) {
  const Database db = Database::Open(folder, /*read_only=*/true);
  if (db.image_options().format != format)
    throw InputError(folder.string(), "", fmt::format("stores its images as {}, the import asks for {}: give --format {}",
                                                      ImageFormatName(db.image_options().format), ImageFormatName(format),
                                                      ImageFormatName(db.image_options().format)));
  const std::vector<Camera>& stored = db.Cameras();
  if (stored.size() != cameras.size())
    throw InputError(folder.string(), "", fmt::format("holds a database of {} cameras, the calibration has {}: import into another folder",
                                                      stored.size(), cameras.size()));
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (stored[c].name != cameras[c].name)
      throw InputError(folder.string(), fmt::format("camera {}", c),
                       fmt::format("is '{}' in the database, '{}' in the calibration", stored[c].name, cameras[c].name));
    const std::string difference = CalibrationDifference(stored[c], cameras[c]);
    if (!difference.empty())
      throw InputError(folder.string(), fmt::format("camera '{}'", cameras[c].name),
                       "the calibration differs from the database's: " + difference);
  }
  if (db.tracked() || !db.TrackedSequences().empty())
    throw InputError(folder.string(), "", "holds tracked poses: import every sequence before tracking (then vbc track)");
  if (const std::optional<int> id = db.FindSequence(sequence); id && db.Sequence(*id).complete)
    throw InputError(folder.string(), fmt::format("sequence '{}'", sequence), "is already imported: choose another --sequence");
}

DatabaseCreateOptions CreateOptions(const ImportOptions& options, const std::vector<Camera>& cameras, const Json& provenance) {
  DatabaseCreateOptions create;
  create.cameras = cameras;
  create.actor_name = options.actor_name;
  create.tracked = false;
  create.num_facets = 0;
  create.images = options.store;
  create.provenance = Json{{"import", provenance}};
  return create;
}

// Removes what a failed import into a new database wrote: the catalog and the sequence's files
// and plates (folders left empty go too; nothing else of the folder is touched).
void RemoveNewDatabase(const fs::path& out_db, const std::string& sequence, const std::vector<Camera>& cameras) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal", ".lock"})
    fs::remove(out_db / (std::string(kCatalogFileName) + suffix), ec);
  for (const char* kind : {"images", "masks", "videos"}) {
    fs::remove_all(out_db / kind / sequence, ec);
    fs::remove(out_db / kind, ec);  // only when empty
  }
  for (const Camera& camera : cameras) fs::remove(out_db / ImageStore::PlateRef(camera.name), ec);
  fs::remove(out_db / "plates", ec);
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
  return Json{{"sequence", sequence}, {"cameras", num_cameras}, {"frames", num_frames},
              {"images", images_written}, {"frames_skipped", frames_skipped}, {"fps", fps}, {"added", added},
              {"masks", masks}, {"plates", plates}, {"notes", notes}};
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
    const std::string& name = camera;  // clang 14 cannot capture a structured binding
    if (std::none_of(cameras.begin(), cameras.end(), [&](const Camera& c) { return c.name == name; }))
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

  // Everything else the import reads, checked before anything is written: the user's masks
  // (their sizes), the plates, and the database it adds to.
  std::vector<FrameSource> mask_sources;
  if (!options.masks.empty()) {
    for (const Camera& camera : cameras) {
      mask_sources.emplace_back(camera.name, FindSource({}, options.masks, camera.name));
      const cv::Size size = mask_sources.back().size();
      if (size.width != camera.width || size.height != camera.height)
        throw InputError(mask_sources.back().path().string(), fmt::format("camera '{}' masks", camera.name),
                         fmt::format("are {}x{}, the camera's images {}x{}", size.width, size.height, camera.width, camera.height));
    }
  }
  const std::vector<cv::Mat> plates = options.background.empty() ? std::vector<cv::Mat>() : ReadPlateFolder(options.background, cameras);
  const bool existed = fs::exists(out_db / kCatalogFileName);
  if (existed) CheckCanAddTo(out_db, cameras, options.sequence, options.store.format);

  std::string motion_source = "import:" + (options.images.empty() ? options.calibration.parent_path().string()
                                                                   : options.images.string());
  const Json provenance = {{"calibration", options.calibration.string()},
                           {"images", options.images.string()},
                           {"first_frame", options.first_frame},
                           {"masks", options.masks.empty() ? "all 255 (no segmentation)" : options.masks.string()},
                           {"background", options.background.string()},
                           {"world_from_calibration", RowMajor(world_from_calibration)},
                           {"notes", summary.notes}};
  // Only what this call created is removed when it fails (not the catalog of a simultaneous
  // import whose lock made Create fail).
  bool created = false;
  try {
    Database db = existed ? Database::Open(out_db, /*read_only=*/false) : Database::Create(out_db, CreateOptions(options, cameras, provenance));
    created = !existed;
    for (size_t c = 0; c < plates.size(); ++c) db.WritePlate(static_cast<int>(c), plates[c]);
    SequenceInfo info;
    info.name = options.sequence;
    info.motion_source = motion_source;
    info.num_frames = num_frames;
    info.fps = fps;
    info.provenance = Json{{"import", provenance}};
    const int sequence_id = db.FindOrAddSequence(info);
    // A killed import resumes like a capture: the frames stored already are passed over (an mp4
    // sequence restarts from frame 0, FindOrAddSequence).
    std::vector<bool> stored(num_frames, false);
    for (const int f : db.CompletedFrames(sequence_id))
      if (f >= 0 && f < num_frames) stored[f] = true;
    for (int f = 0; f < num_frames; ++f) {
      if (stored[f]) {
        ++summary.frames_skipped;
        continue;
      }
      FrameInput input;
      input.frame = f;
      input.views.resize(cameras.size());
      for (size_t c = 0; c < cameras.size(); ++c) {
        input.views[c].image = ReadFrame(&sources[c], cameras[c], options.first_frame, f);
        if (mask_sources.empty()) {
          input.views[c].mask = cv::Mat(input.views[c].image.size(), CV_8UC1, cv::Scalar(255));
        } else {
          cv::Mat grey;
          cv::cvtColor(ReadFrame(&mask_sources[c], cameras[c], options.first_frame, f), grey, cv::COLOR_BGR2GRAY);
          input.views[c].mask = grey > 127;
        }
      }
      db.WriteFrame(sequence_id, input);
      summary.images_written += static_cast<int64_t>(cameras.size());
    }
    db.MarkSequenceComplete(sequence_id);
  } catch (...) {
    // Leave no half-imported database behind (only what this call created).
    if (created) RemoveNewDatabase(out_db, options.sequence, cameras);
    throw;
  }
  summary.added = existed;
  summary.masks = !mask_sources.empty();
  summary.plates = !plates.empty();
  summary.num_cameras = static_cast<int>(cameras.size());
  summary.num_frames = num_frames;
  summary.fps = fps;
  return summary;
}

}  // namespace vbc
