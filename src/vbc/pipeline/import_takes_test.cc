// `vbc db import` of a whole capture folder (one subfolder per take): every take a sequence of its
// name, masks and keypoints from the same-named subfolders, a rerun passing over what is
// imported, and a single take as before.
#include "vbc/pipeline/import_takes.h"

#include <gtest/gtest.h>

#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/database/database_test_util.h"
#include "vbc/pipeline/stored_keypoints.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

// <root>/takes/<take>/<camera>/NNNN.png (grey levels that name the take and frame), masks for
// the first take only (<root>/masks/<take>/<camera>/), keypoints for the second only
// (<root>/pose/<take>/<camera>_json/, one BODY_25 person per file), and cameras.json.
void WriteTakes(const fs::path& root, const std::vector<std::string>& takes, int frames) {
  const std::vector<Camera> cameras = testing::TestCameras();
  fs::remove_all(root);
  fs::create_directories(root);
  WriteCamerasJson(root / "cameras.json", cameras);
  std::string points;
  for (int k = 0; k < 25; ++k) points += fmt::format("{}{}, {}, 0.8", k ? ", " : "", 10 + k, 8 + k);
  for (size_t t = 0; t < takes.size(); ++t) {
    for (const Camera& c : cameras) {
      const fs::path images = root / "takes" / takes[t] / c.name;
      fs::create_directories(images);
      for (int f = 0; f < frames; ++f) {
        ASSERT_TRUE(cv::imwrite((images / fmt::format("{:04d}.png", f)).string(),
                                cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(40 * t + 10 * f, 20, 200))));
        if (t == 0) {
          fs::create_directories(root / "masks" / takes[t] / c.name);
          cv::Mat mask = cv::Mat::zeros(c.height, c.width, CV_8UC1);
          cv::circle(mask, cv::Point(20, 20), 8, cv::Scalar(255), cv::FILLED);
          ASSERT_TRUE(cv::imwrite((root / "masks" / takes[t] / c.name / fmt::format("{:04d}.png", f)).string(), mask));
        }
        if (t == 1) {
          const fs::path pose = root / "pose" / takes[t] / (c.name + "_json");
          fs::create_directories(pose);
          std::ofstream(pose / fmt::format("{}.{:04d}.json", c.name, f)) << "{\"people\": [{\"pose_keypoints_2d\": [" << points << "]}]}";
        }
      }
    }
  }
}

TEST(ImportTakes, AFolderOfTakesBecomesOneSequencePerTake) {
  const fs::path root = testing::TempDir("import_takes_src");
  WriteTakes(root, {"walk", "kick"}, 3);
  const fs::path out = testing::FreshDatabaseDir("import_takes_db");
  ImportOptions options;
  options.calibration = root / "cameras.json";
  options.images = root / "takes";
  options.masks = root / "masks";
  const ImportTakesSummary summary = ImportTakes(options, root / "pose", out);
  ASSERT_EQ(summary.imported.size(), 2u);
  EXPECT_EQ(summary.imported[0].sequence, "kick");  // name order
  EXPECT_EQ(summary.imported[1].sequence, "walk");
  EXPECT_FALSE(summary.imported[0].masks);
  EXPECT_TRUE(summary.imported[1].masks);
  EXPECT_FALSE(summary.keypoints[0].empty());
  EXPECT_TRUE(summary.keypoints[1].empty());
  EXPECT_EQ(summary.ToJson()["takes"].size(), 2u);
  {
    const Database db = Database::Open(out);
    ASSERT_EQ(db.Sequences().size(), 2u);
    const int kick = *db.FindSequence("kick"), walk = *db.FindSequence("walk");
    EXPECT_EQ(db.ReadImage(walk, 2, 1).at<cv::Vec3b>(5, 5), cv::Vec3b(20, 20, 200));
    EXPECT_EQ(db.ReadImage(kick, 2, 1).at<cv::Vec3b>(5, 5), cv::Vec3b(60, 20, 200));
    EXPECT_EQ(cv::countNonZero(db.ReadMask(walk, 0, 0)), cv::countNonZero(db.ReadMask(walk, 0, 0) > 127));
    EXPECT_LT(cv::countNonZero(db.ReadMask(walk, 0, 0)), 64 * 48 / 2);    // the take's masks
    EXPECT_EQ(cv::countNonZero(db.ReadMask(kick, 0, 0)), 64 * 48);        // none: all 255
  }
  EXPECT_FALSE(StoredKeypoints(out, "kick").empty());
  EXPECT_TRUE(StoredKeypoints(out, "walk").empty());

  // Run again: both takes are there, nothing is imported twice.
  const ImportTakesSummary again = ImportTakes(options, root / "pose", out);
  EXPECT_TRUE(again.imported.empty());
  EXPECT_EQ(again.skipped, (std::vector<std::string>{"kick", "walk"}));
  EXPECT_EQ(Database::Open(out).Sequences().size(), 2u);

  // One name for several takes, or one take's frame range, is refused.
  ImportOptions named = options;
  named.sequence = "walk";
  EXPECT_THROW(ImportTakes(named, {}, testing::FreshDatabaseDir("import_takes_named")), InputError);
  ImportOptions ranged = options;
  ranged.num_frames = 2;
  EXPECT_THROW(ImportTakes(ranged, {}, testing::FreshDatabaseDir("import_takes_ranged")), InputError);

  // A folder of one take's cameras is one sequence, as before.
  ImportOptions single = options;
  single.images = root / "takes" / "walk";
  single.masks.clear();
  single.sequence = "only";
  const fs::path out_single = testing::FreshDatabaseDir("import_takes_single");
  const ImportTakesSummary one = ImportTakes(single, {}, out_single);
  ASSERT_EQ(one.imported.size(), 1u);
  EXPECT_EQ(one.ToJson()["sequence"], "only");
}

}  // namespace
}  // namespace vbc
