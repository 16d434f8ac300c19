#pragma once

// Import of a real multi-view capture (calibration + one image folder or one video per camera)
// into an UNTRACKED vbc database: no poses, no registration, num_facets 0. No segmentation is
// available for real footage, so every mask is all 255 (the whole image is "foreground");
// consumers that need silhouettes must compute them. Pose import is not implemented yet.
//
// Layout of the sources, for each calibrated camera NAME:
//   - images/NAME/ holding the frames as .png/.jpg/.jpeg/.bmp/.tif, taken in file-name order
//     (frame i = i-th file), or
//   - images/NAME.mp4 (or .avi/.mov/.mkv), or an explicit per-camera path in `videos`.
// Every frame of the range must exist for every camera; otherwise InputError
// "camera 'NAME': missing frames: frame K ...". Image sizes must equal the calibration's;
// a source smaller than the calibration by at most `size_tolerance_px` per axis is accepted by
// taking the source size as the camera's (the image is assumed cropped at the right/bottom,
// intrinsics kept), and noted in the summary — Pose2Sim's cam01.mp4 and cam02.mp4 are
// 1080x1920 while its calibration says 1088x1920 (cam03/cam04 are 1088x1920).
//
// One call for the `vbc db import` command:
//   ImportOptions o; o.calibration = ...; o.images = ...; o.sequence = ...;
//   const ImportSummary s = ImportCapture(o, out_db);  // then print s.ToJson() / s.notes

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vbc/camera/camera.h"
#include "vbc/database/image_store.h"
#include "vbc/util/json_io.h"

namespace vbc {

struct ImportOptions {
  // Calibration: a vbc .json, an EasyMocap folder or intri*.yml, or a Qualisys .qca.txt/.qca.
  std::filesystem::path calibration;
  // Folder with one subfolder of images, or one video <camera>.<ext>, per camera.
  std::filesystem::path images;
  // Explicit per-camera videos (camera name -> file); overrides `images` for those cameras.
  std::map<std::string, std::filesystem::path> videos;
  std::string sequence = "import";
  int first_frame = 0;   // first source frame imported
  int num_frames = -1;   // -1: all frames the sources have (the longest camera decides)
  double fps = 0;        // 0: the videos' rate, or 25 for image folders
  ImageStoreOptions store;  // how the database stores images (png, jpeg, mp4)
  int size_tolerance_px = 0;
  std::string actor_name = "imported";
  // The calibration world's up axis ("+x" ... "-z"), turned onto vbc's +Y (the floor stays at
  // height 0); "auto" = the axis the cameras' image-up directions agree on (Qualisys and most
  // lab calibrations are +Z up); "keep" = no change.
  std::string world_up = "auto";

  void Check() const;
};

struct ImportSummary {
  std::string sequence;
  int num_cameras = 0;
  int num_frames = 0;
  int64_t images_written = 0;
  double fps = 0;
  std::vector<std::string> notes;  // adjustments made (size tolerance), for the user
  Json ToJson() const;
};

// Reads the calibration by extension (see ImportOptions::calibration).
std::vector<Camera> ReadAnyCalibration(const std::filesystem::path& path);

// Creates `out_db` (must not already hold a database) and imports the capture into one complete
// sequence, its world turned +Y up (ImportOptions::world_up; the rotation is stored in the
// provenance as "world_from_calibration"). InputError on bad input; a failed import leaves no
// catalog behind.
ImportSummary ImportCapture(const ImportOptions& options, const std::filesystem::path& out_db);

}  // namespace vbc
