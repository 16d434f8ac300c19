#pragma once

// Import of a real multi-view capture (calibration + one image folder or one video per camera)
// into an UNTRACKED vbc database: no poses, no registration, num_facets 0. Without masks of the
// user's (`masks`) every mask is all 255 (the whole image is "foreground") until `vbc db segment`
// makes them; clean plates (`background`) are stored with it (plates/, plate_files.h).
//
// A studio's capture is one import per basic motion: importing into a database that exists adds
// the sequence, provided the calibration (after the same world turn and size tolerance) is the
// database's, camera for camera (InputError naming the camera and what differs otherwise), the
// database is not tracked yet, and it has no complete sequence of that name. An interrupted
// import is resumed by running it again: the frames it stored are passed over (as a capture's).
//
// Layout of the sources, for each calibrated camera NAME:
//   - images/NAME/ holding the frames as .png/.jpg/.jpeg/.bmp/.tif, taken in file-name order
//     (frame i = i-th file), or
//   - images/NAME.mp4 (or .avi/.mov/.mkv), or an explicit per-camera path in `videos`;
//   - masks/NAME/ (or masks/NAME.mp4) likewise, grey > 127 is the actor, the images' size;
//   - background/NAME.png (or a folder background/NAME/ of plates, their median).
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
  // The user's masks: one subfolder of masks, or one mask video, per camera (empty = none).
  std::filesystem::path masks;
  // Clean background plates: <camera>.png, or a folder <camera>/ of plates (empty = none).
  std::filesystem::path background;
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
  int frames_skipped = 0;          // stored already by an interrupted run of the same import
  double fps = 0;
  bool added = false;              // added to an existing database
  bool masks = false;              // the user's masks imported (else all 255)
  bool plates = false;             // clean plates stored
  std::vector<std::string> notes;  // adjustments made (size tolerance), for the user
  Json ToJson() const;
};

// Reads the calibration by extension (see ImportOptions::calibration).
std::vector<Camera> ReadAnyCalibration(const std::filesystem::path& path);

// Creates `out_db`, or adds to the database it holds (see above), and imports the capture into one
// complete sequence, its world turned +Y up (ImportOptions::world_up; the rotation is stored in
// the provenance as "world_from_calibration"). InputError on bad input, found before anything is
// written where it can be (sizes, sources, plates, the calibration against the database's); a
// failed import into a new folder leaves no catalog behind.
// A whole capture in one folder: the names of `images`' subfolders that hold a source
// (<camera>/ or <camera>.mp4) for at least one of `cameras`, sorted; each is one take (sequence).
// Empty when `images` itself holds a camera's source (one take) or is no folder.
std::vector<std::string> FindTakes(const std::filesystem::path& images, const std::vector<std::string>& cameras);

ImportSummary ImportCapture(const ImportOptions& options, const std::filesystem::path& out_db);

}  // namespace vbc
