#include "vbc/database/capture_import.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <chrono>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/camera/world_axes.h"
#include "vbc/database/catalog.h"
#include "vbc/database/database_test_util.h"
#include "vbc/database/db_info.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

cv::Mat NoiseImage(int width, int height, int seed) {
  cv::Mat image(height, width, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

// Writes <root>/images/<camera>/NNNN.png for `frames` frames and <root>/cameras.json.
std::vector<Camera> WriteCapture(const fs::path& root, int frames) {
  const std::vector<Camera> cameras = testing::TestCameras();
  fs::remove_all(root);
  fs::create_directories(root);
  WriteCamerasJson(root / "cameras.json", cameras);
  for (size_t c = 0; c < cameras.size(); ++c) {
    fs::create_directories(root / "images" / cameras[c].name);
    for (int f = 0; f < frames; ++f)
      cv::imwrite((root / "images" / cameras[c].name / fmt::format("{:04d}.png", f)).string(),
                  NoiseImage(cameras[c].width, cameras[c].height, 100 * f + static_cast<int>(c)));
  }
  return cameras;
}

TEST(CaptureImport, ImageFoldersRoundTrip) {
  const fs::path root = testing::TempDir("import_src");
  const std::vector<Camera> cameras = WriteCapture(root, 5);
  const fs::path out = testing::FreshDatabaseDir("import_db");
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  options.sequence = "take1";
  options.first_frame = 1;
  options.num_frames = 3;
  const ImportSummary summary = ImportCapture(options, out);
  EXPECT_EQ(summary.num_cameras, 3);
  EXPECT_EQ(summary.num_frames, 3);
  EXPECT_EQ(summary.images_written, 9);

  const VerifyReport report = VerifyDatabase(out);
  EXPECT_TRUE(report.ok()) << report.ToText();
  Database db = Database::Open(out);
  EXPECT_FALSE(db.tracked());
  EXPECT_FALSE(DatabaseInfoJson(db)["tracked"].get<bool>());
  ASSERT_EQ(db.Sequences().size(), 1u);
  const SequenceInfo seq = db.Sequences()[0];
  EXPECT_EQ(seq.name, "take1");
  EXPECT_TRUE(seq.complete);
  for (int f = 0; f < 3; ++f) {
    for (int c = 0; c < 3; ++c) {
      const cv::Mat expected = NoiseImage(cameras[c].width, cameras[c].height, 100 * (f + 1) + c);
      const cv::Mat got = db.ReadImage(seq.id, f, c);
      ASSERT_EQ(got.size(), expected.size());
      EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0) << "frame " << f << " camera " << c;
      const cv::Mat mask = db.ReadMask(seq.id, f, c);
      EXPECT_EQ(cv::countNonZero(mask != 255), 0);
    }
  }
}

// Writes <root>/masks/<camera>/NNNN.png (a disc at a frame-dependent place) and
// <root>/plates/<camera>.png.
void WriteMasksAndPlates(const fs::path& root, const std::vector<Camera>& cameras, int frames) {
  for (size_t c = 0; c < cameras.size(); ++c) {
    fs::create_directories(root / "masks" / cameras[c].name);
    for (int f = 0; f < frames; ++f) {
      cv::Mat mask = cv::Mat::zeros(cameras[c].height, cameras[c].width, CV_8UC1);
      cv::circle(mask, cv::Point(10 + 3 * f, 12), 6, cv::Scalar(200), cv::FILLED);  // grey > 127
      cv::imwrite((root / "masks" / cameras[c].name / fmt::format("{:04d}.png", f)).string(), mask);
    }
    fs::create_directories(root / "plates");
    cv::imwrite((root / "plates" / (cameras[c].name + ".png")).string(),
                NoiseImage(cameras[c].width, cameras[c].height, 7000 + static_cast<int>(c)));
  }
}

TEST(CaptureImport, MasksAndPlatesAreStoredAndSequencesAddUp) {
  const fs::path root = testing::TempDir("import_masks_src");
  const std::vector<Camera> cameras = WriteCapture(root, 4);
  WriteMasksAndPlates(root, cameras, 4);
  const fs::path out = testing::FreshDatabaseDir("import_masks_db");
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  options.masks = root / "masks";
  options.background = root / "plates";
  options.sequence = "walk";
  const ImportSummary first = ImportCapture(options, out);
  EXPECT_FALSE(first.added);
  EXPECT_TRUE(first.masks);
  EXPECT_TRUE(first.plates);
  {
    const Database db = Database::Open(out);
    const int id = db.Sequences()[0].id;
    for (size_t c = 0; c < cameras.size(); ++c) {
      // Masks binarized (grey 200 -> 255), frame for frame; plates as given.
      cv::Mat expected = cv::Mat::zeros(cameras[c].height, cameras[c].width, CV_8UC1);
      cv::circle(expected, cv::Point(10 + 3 * 2, 12), 6, cv::Scalar(255), cv::FILLED);
      EXPECT_EQ(cv::countNonZero(db.ReadMask(id, 2, static_cast<int>(c)) != expected), 0) << c;
      const cv::Mat plate = cv::imread((root / "plates" / (cameras[c].name + ".png")).string());
      EXPECT_EQ(cv::norm(db.ReadPlate(static_cast<int>(c)), plate, cv::NORM_INF), 0.0) << c;
    }
  }
  // A second basic motion with the same calibration adds a sequence.
  options.sequence = "kick";
  options.masks.clear();
  options.num_frames = 2;
  const ImportSummary second = ImportCapture(options, out);
  EXPECT_TRUE(second.added);
  EXPECT_FALSE(second.masks);
  {
    const Database db = Database::Open(out);
    ASSERT_EQ(db.Sequences().size(), 2u);
    EXPECT_EQ(db.Sequences()[1].name, "kick");
    EXPECT_EQ(db.Sequences()[1].num_frames, 2);
    EXPECT_EQ(cv::countNonZero(db.ReadMask(db.Sequences()[1].id, 0, 0)), cameras[0].width * cameras[0].height);
    EXPECT_TRUE(VerifyDatabase(out).ok());
  }
  // The same sequence again is refused; so is another calibration, and another image format.
  EXPECT_THROW(ImportCapture(options, out), InputError);
  options.sequence = "jump";
  std::vector<Camera> moved = cameras;
  moved[1].fx *= 1.01;
  WriteCamerasJson(root / "moved.json", moved);
  ImportOptions other = options;
  other.calibration = root / "moved.json";
  try {
    ImportCapture(other, out);
    FAIL() << "another calibration was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cameras[1].name), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("intrinsics"), std::string::npos) << e.what();
  }
  other = options;
  other.store.format = ImageFormat::kJpeg;
  EXPECT_THROW(ImportCapture(other, out), InputError);
  EXPECT_EQ(Database::Open(out).Sequences().size(), 2u);
}

TEST(CaptureImport, BadMasksAndPlatesAreRefusedBeforeAnythingIsWritten) {
  const fs::path root = testing::TempDir("import_badmasks_src");
  const std::vector<Camera> cameras = WriteCapture(root, 3);
  WriteMasksAndPlates(root, cameras, 3);
  const fs::path out = testing::FreshDatabaseDir("import_badmasks_db");
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  options.background = root / "plates";
  // A plate of the wrong size.
  cv::imwrite((root / "plates" / (cameras[0].name + ".png")).string(), NoiseImage(8, 6, 1));
  EXPECT_THROW(ImportCapture(options, out), InputError);
  EXPECT_FALSE(fs::exists(out / kCatalogFileName));
  // Masks for fewer frames than the images: the error names the mask folder and the frame.
  options.background.clear();
  options.masks = root / "masks";
  fs::remove(root / "masks" / cameras[2].name / "0002.png");
  try {
    ImportCapture(options, out);
    FAIL() << "masks for fewer frames were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("masks"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out / kCatalogFileName));
  // Masks of another size.
  cv::imwrite((root / "masks" / cameras[1].name / "0000.png"), cv::Mat::zeros(5, 5, CV_8UC1));
  EXPECT_THROW(ImportCapture(options, out), InputError);
}

TEST(CaptureImport, WorldUpGivenKeptOrRefused) {
  const fs::path root = testing::TempDir("import_up_src");
  const std::vector<Camera> cameras = WriteCapture(root, 2);
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  // The test cameras are +Y up: auto and keep change nothing.
  for (const char* up : {"auto", "keep"}) {
    options.world_up = up;
    const fs::path out = testing::FreshDatabaseDir(std::string("import_up_") + up);
    EXPECT_TRUE(ImportCapture(options, out).notes.empty());
    const Database db = Database::Open(out);
    for (size_t c = 0; c < cameras.size(); ++c)
      EXPECT_LT((db.Cameras()[c].cam_from_world.matrix() - cameras[c].cam_from_world.matrix()).norm(), 1e-9);
  }
  // Said to be +X up: turned so that +X becomes +Y, the projections unchanged.
  options.world_up = "+x";
  const fs::path out = testing::FreshDatabaseDir("import_up_x");
  EXPECT_EQ(ImportCapture(options, out).notes.size(), 1u);
  const Database db = Database::Open(out);
  const Vec3d point(0.3, 1.0, 0.2);
  const Vec3d turned = YUpFromWorld(Vec3d::UnitX()) * point;
  EXPECT_NEAR(turned.y(), 0.3, 1e-12);
  for (size_t c = 0; c < cameras.size(); ++c) {
    Vec2d a, b;
    if (!cameras[c].Project(point, &a)) continue;
    ASSERT_TRUE(db.Cameras()[c].Project(turned, &b));
    EXPECT_LT((a - b).norm(), 1e-6);
  }
  options.world_up = "up";
  EXPECT_THROW(ImportCapture(options, testing::FreshDatabaseDir("import_up_bad")), InputError);
}

TEST(CaptureImport, MissingFrameNamesCameraAndFrame) {
  const fs::path root = testing::TempDir("import_missing");
  WriteCapture(root, 4);
  fs::remove(root / "images" / "c1" / "0003.png");
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  const fs::path out = testing::FreshDatabaseDir("import_missing_db");
  try {
    ImportCapture(options, out);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'c1'"), std::string::npos) << what;
    EXPECT_NE(what.find("missing frames"), std::string::npos) << what;
    EXPECT_NE(what.find("frame 3"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(out / kCatalogFileName));
  // Nor the files of the frames imported before the failure (files no catalog lists, issue 26).
  EXPECT_FALSE(fs::exists(out / "images")) << "left behind";
  EXPECT_FALSE(fs::exists(out / "masks")) << "left behind";
  // A camera with no source at all.
  fs::remove_all(root / "images" / "c2");
  EXPECT_THROW(ImportCapture(options, testing::FreshDatabaseDir("import_missing_db2")), InputError);
}

// A `db import` killed with SIGKILL is resumed by running it again, like a capture: the frames it
// stored are passed over, the rest imported, and the database equals an uninterrupted import;
// until then verify reports the half-imported database (it said OK, issue 26).
TEST(CaptureImport, KilledImportIsResumedByRunningItAgain) {
  const fs::path root = testing::TempDir("import_kill_src");
  const int num_frames = 60;
  const std::vector<Camera> cameras = WriteCapture(root, num_frames);
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  options.sequence = "take";
  const auto start = std::chrono::steady_clock::now();
  ImportCapture(options, testing::FreshDatabaseDir("import_kill_reference"));
  const double import_us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();

  // Kill a run part-way, again from an empty folder with the kill moved earlier (the run finished)
  // or later (nothing stored yet), until one leaves a half-imported database.
  const fs::path out = testing::FreshDatabaseDir("import_kill_db");
  bool half_imported = false;
  double share = 0.4;
  for (int attempt = 0; attempt < 12 && !half_imported; ++attempt) {
    fs::remove_all(out);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        ImportCapture(options, out);
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(share * import_us)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    if (WIFEXITED(status)) {
      EXPECT_EQ(WEXITSTATUS(status), 0);
      share /= 2;  // finished before the kill
      continue;
    }
    const bool stored_some = fs::exists(out / kCatalogFileName) && Database::Open(out).TotalFrameCount() > 0;
    if (!stored_some) {
      share *= 1.5;
      continue;
    }
    half_imported = !Database::Open(out).Sequences().at(0).complete;
  }
  ASSERT_TRUE(half_imported) << "no kill interrupted the import after its first frame";
  EXPECT_FALSE(VerifyDatabase(out).ok()) << "a half-imported database is not OK";
  const int stored = fs::exists(out / kCatalogFileName) ? static_cast<int>(Database::Open(out).TotalFrameCount()) : 0;
  const ImportSummary summary = ImportCapture(options, out);
  EXPECT_EQ(summary.frames_skipped, stored);
  EXPECT_EQ(summary.images_written, static_cast<int64_t>(cameras.size()) * (num_frames - stored));
  const VerifyReport report = VerifyDatabase(out);
  EXPECT_TRUE(report.ok()) << report.ToText();
  const Database db = Database::Open(out);
  ASSERT_EQ(db.TotalFrameCount(), num_frames);
  for (int f = 0; f < num_frames; f += 7)
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(cv::norm(db.ReadImage(1, f, c), NoiseImage(cameras[c].width, cameras[c].height, 100 * f + c),
                         cv::NORM_INF), 0);
}

TEST(CaptureImport, SizeMismatchIsAnError) {
  const fs::path root = testing::TempDir("import_size");
  std::vector<Camera> cameras = WriteCapture(root, 2);
  cameras[0].width += 4;
  WriteCamerasJson(root / "cameras.json", cameras);
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "images";
  EXPECT_THROW(ImportCapture(options, testing::FreshDatabaseDir("import_size_db")), InputError);
  options.size_tolerance_px = 4;
  const ImportSummary summary = ImportCapture(options, testing::FreshDatabaseDir("import_size_db"));
  EXPECT_EQ(summary.notes.size(), 1u);
}

TEST(CaptureImport, Pose2SimVideosWithQualisysCalibration) {
  const fs::path demo = testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson";
  VBC_REQUIRE_FILE(demo / "calibration/Calib.qca.txt");
  VBC_REQUIRE_FILE(demo / "videos/cam01.mp4");
  ImportOptions options;
  options.calibration = demo / "calibration/Calib.qca.txt";
  options.images = demo / "videos";
  options.sequence = "single_person";
  options.store.format = ImageFormat::kJpeg;
  // cam01.mp4 and cam02.mp4 are 1080 wide (cv::VideoCapture), the calibration says 1088:
  // refused without a tolerance.
  EXPECT_THROW(ImportCapture(options, testing::FreshDatabaseDir("import_p2s_strict")), InputError);
  options.size_tolerance_px = 8;
  const fs::path out = testing::FreshDatabaseDir("import_p2s");
  const ImportSummary summary = ImportCapture(options, out);
  EXPECT_EQ(summary.num_cameras, 4);
  EXPECT_EQ(summary.num_frames, 100);
  EXPECT_EQ(summary.images_written, 400);
  EXPECT_NEAR(summary.fps, 60, 0.5);
  // QTM's world is +Z up: turned onto vbc's +Y.
  ASSERT_EQ(summary.notes.size(), 3u);
  EXPECT_NE(summary.notes[0].find("world turned +z up"), std::string::npos) << summary.notes[0];
  EXPECT_NE(summary.notes[1].find("cam01"), std::string::npos);
  EXPECT_NE(summary.notes[2].find("cam02"), std::string::npos);
  VerifyOptions verify;
  const VerifyReport report = VerifyDatabase(out, verify);
  EXPECT_TRUE(report.ok()) << report.ToText();
  Database db = Database::Open(out);
  const Json info = DatabaseInfoJson(db);
  EXPECT_FALSE(info["tracked"].get<bool>());
  EXPECT_EQ(info["cameras"].get<int>(), 4);
  EXPECT_EQ(info["frames"].get<int>(), 100);
  EXPECT_EQ(db.Cameras()[0].width, 1080);
  EXPECT_EQ(db.Cameras()[1].width, 1080);
  EXPECT_EQ(db.Cameras()[2].width, 1088);
  EXPECT_EQ(db.ReadImage(db.Sequences()[0].id, 50, 2).size(), cv::Size(1088, 1920));
  EXPECT_EQ(DetectUpAxis(db.Cameras()).axis, "+y");

  // A point seen in all four views reprojects consistently: the actor's cyan cap, found by colour
  // in each imported image, triangulated from the four calibrated cameras (linear least squares on
  // undistorted rays), projects back onto each view's cap.
  const int seq = db.Sequences()[0].id;
  for (int frame : {0, 30, 60, 99}) {
    std::vector<Vec2d> caps;
    std::vector<double> cap_radius;
    for (int c = 0; c < 4; ++c) {
      const cv::Mat image = db.ReadImage(seq, frame, c);
      cv::Mat hsv, cyan;
      cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
      cv::inRange(hsv, cv::Scalar(84, 110, 90), cv::Scalar(96, 255, 255), cyan);
      cyan.rowRange(cyan.rows / 2, cyan.rows).setTo(0);  // the cap is in the upper half
      cv::Mat labels, stats, centroids;
      const int n = cv::connectedComponentsWithStats(cyan, labels, stats, centroids);
      int best = 0;
      for (int i = 1; i < n; ++i) {
        if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
      }
      ASSERT_GT(best, 0) << "no cap in camera " << c << " frame " << frame;
      EXPECT_GT(stats.at<int>(best, cv::CC_STAT_AREA), 500) << c;
      caps.push_back(Vec2d(centroids.at<double>(best, 0), centroids.at<double>(best, 1)));
      cap_radius.push_back(std::sqrt(stats.at<int>(best, cv::CC_STAT_AREA) / M_PI));
    }
    // Nearest point to the four rays.
    Mat3d a = Mat3d::Zero();
    Vec3d b = Vec3d::Zero();
    for (int c = 0; c < 4; ++c) {
      const Camera& cam = db.Cameras()[c];
      const Vec3d o = cam.CenterInWorld(), d = cam.UnprojectDirection(caps[c]);
      const Mat3d p = Mat3d::Identity() - d * d.transpose();
      a += p;
      b += p * o;
    }
    const Vec3d point = a.ldlt().solve(b);
    for (int c = 0; c < 4; ++c) {
      const Camera& cam = db.Cameras()[c];
      const Vec3d o = cam.CenterInWorld(), d = cam.UnprojectDirection(caps[c]);
      EXPECT_LT((point - o - d * d.dot(point - o)).norm(), 0.05) << "ray " << c << " misses the point";
    }
    EXPECT_GT(point.y(), 1.2) << "cap height (+y up after the import)";
    EXPECT_LT(point.y(), 2.1);
    for (int c = 0; c < 4; ++c) {
      Vec2d projected;
      ASSERT_TRUE(db.Cameras()[c].Project(point, &projected));
      // The cap's centroid is a slightly different surface point in each view (it is ~20 cm
      // across): the reprojection must land on the cap, within its radius in that image.
      EXPECT_LT((projected - caps[c]).norm(), cap_radius[c]) << "camera " << c << " frame " << frame;
    }
  }
}

}  // namespace
}  // namespace vbc
