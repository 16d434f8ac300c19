// Test fixtures of the pipeline: small studio captures of an actor, and masks overwritten to make
// bad databases.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/capture.h"
#include "vbc/util/test_paths.h"

namespace vbc::testing {

// A 6-camera ring at 240x180 filming `motions` with `actor`, `frames` frames each (CaptureOptions'
// syntax), untracked (or tracked, the stored poses the true ones plus `noise_m` of tracking
// noise); returns the database folder.
inline std::filesystem::path CaptureSmallDatabase(const Actor& actor, const std::string& name,
                                                  std::vector<std::string> motions, bool untracked = true,
                                                  double noise_m = 0.01, const std::string& frames = "3") {
  namespace fs = std::filesystem;
  const fs::path dir = TempDir(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<Camera> cameras;
  for (int c = 0; c < 6; ++c) {
    const double a = 2 * M_PI * c / 6 + 0.2;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3.2 * std::sin(a), 1.2 + 0.3 * (c % 2), 3.2 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 50, 240, 180));
  }
  WriteCamerasJson(dir / "rig.json", cameras);
  CaptureOptions o;
  o.rig = (dir / "rig.json").string();
  o.motions = std::move(motions);
  o.frames = frames;
  o.fps = 30;
  o.untracked = untracked;
  o.noise.mean_joint_error_m = noise_m;
  o.quiet = true;
  CaptureDatabase(o, actor, dir / "db");
  return dir / "db";
}

// Every mask of camera `camera` (-1 = all cameras) set to `value` (0: sees nothing, 255: no
// segmentation).
inline void OverwriteMasks(const std::filesystem::path& db_folder, int camera, uint8_t value) {
  const Database db = Database::Open(db_folder);
  for (const SequenceInfo& s : db.Sequences()) {
    for (int f = 0; f < s.num_frames; ++f) {
      for (int c = 0; c < db.NumCameras(); ++c) {
        if (camera >= 0 && c != camera) continue;
        const FrameViewRecord view = db.LoadFrameView(s.id, f, c);
        const Camera& cam = db.Cameras()[c];
        ASSERT_TRUE(cv::imwrite((db_folder / view.mask_ref).string(), cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(value))));
      }
    }
  }
}

}  // namespace vbc::testing
