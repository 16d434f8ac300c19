// `vbc db export` and back: a database written out as plain files, read back sequence by sequence
// with `vbc db import` (images, masks, plates and cameras equal), for PNG and mp4 storage.
#include "vbc/database/db_export.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/capture_import.h"
#include "vbc/database/catalog.h"
#include "vbc/database/database_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

fs::path MakeDatabase(const std::string& name, ImageFormat format) {
  const fs::path folder = testing::FreshDatabaseDir(name);
  const DatabaseCreateOptions options = testing::TestOptions(/*tracked=*/false, /*num_facets=*/0, format);
  Database db = Database::Create(folder, options);
  for (const char* sequence : {"walk", "kick"}) {
    const int id = db.FindOrAddSequence(testing::TestSequence(sequence, 3));
    for (int f = 0; f < 3; ++f) db.WriteFrame(id, testing::TestFrame(options, id, f));
    db.MarkSequenceComplete(id);
  }
  for (int c = 0; c < db.NumCameras(); ++c)
    db.WritePlate(c, cv::Mat(db.Cameras()[c].height, db.Cameras()[c].width, CV_8UC3, cv::Scalar(10 * c, 90, 200)));
  return folder;
}

void ExpectRoundTrip(ImageFormat format, double max_image_error) {
  const std::string tag = ImageFormatName(format);
  const fs::path original = MakeDatabase("export_src_" + tag, format);
  const fs::path out = testing::TempDir("export_out_" + tag);
  fs::remove_all(out);
  ExportOptions options;
  options.quiet = true;
  const ExportSummary summary = ExportDatabase(options, original, out);
  EXPECT_EQ(summary.sequences, 2);
  EXPECT_EQ(summary.images, 2 * 3 * 3);
  EXPECT_EQ(summary.plates, 3);
  EXPECT_TRUE(fs::exists(out / "calibration" / "intri.yml"));
  EXPECT_TRUE(fs::exists(out / "import.sh"));
  EXPECT_FALSE(fs::exists(out.string() + ".partial"));
  // Read back as the import.sh commands do.
  const fs::path back = testing::FreshDatabaseDir("export_back_" + tag);
  for (const char* sequence : {"walk", "kick"}) {
    ImportOptions import;
    import.calibration = out / "calibration";
    import.images = out / sequence / "images";
    import.masks = out / sequence / "masks";
    import.background = out / "plates";
    import.sequence = sequence;
    import.fps = 30;
    ImportCapture(import, back);
  }
  const Database a = Database::Open(original), b = Database::Open(back);
  ASSERT_EQ(a.NumCameras(), b.NumCameras());
  for (int c = 0; c < a.NumCameras(); ++c) {
    EXPECT_EQ(a.Cameras()[c].name, b.Cameras()[c].name);
    EXPECT_NEAR(a.Cameras()[c].fx, b.Cameras()[c].fx, 1e-6);
    EXPECT_LT((a.Cameras()[c].CenterInWorld() - b.Cameras()[c].CenterInWorld()).norm(), 1e-6);
    EXPECT_EQ(cv::norm(a.ReadPlate(c), b.ReadPlate(c), cv::NORM_INF), 0.0);
  }
  ASSERT_EQ(b.Sequences().size(), 2u);
  for (int s = 0; s < 2; ++s) {
    const SequenceInfo sa = a.Sequences()[s], sb = b.Sequences()[s];
    EXPECT_EQ(sa.name, sb.name);
    ASSERT_EQ(sa.num_frames, sb.num_frames);
    for (int f = 0; f < sa.num_frames; ++f) {
      for (int c = 0; c < a.NumCameras(); ++c) {
        EXPECT_LE(cv::norm(a.ReadImage(sa.id, f, c), b.ReadImage(sb.id, f, c), cv::NORM_INF), max_image_error);
        EXPECT_EQ(cv::norm(a.ReadMask(sa.id, f, c), b.ReadMask(sb.id, f, c), cv::NORM_INF), 0.0);
      }
    }
  }
}

TEST(DatabaseExport, PngDatabaseComesBackIdentical) { ExpectRoundTrip(ImageFormat::kPng, 0.0); }

TEST(DatabaseExport, Mp4DatabaseComesBackAsItsDecodedFrames) {
  // Frames are decoded to PNG: the re-imported PNGs equal what the mp4 decodes to.
  ExpectRoundTrip(ImageFormat::kMp4, 0.0);
}

TEST(DatabaseExport, RefusesAFolderThatHoldsFilesAndAnUnknownSequence) {
  const fs::path original = MakeDatabase("export_bad_src", ImageFormat::kPng);
  const fs::path out = testing::TempDir("export_bad_out");
  fs::remove_all(out);
  fs::create_directories(out);
  WriteCamerasJson(out / "keep.json", testing::TestCameras());
  ExportOptions options;
  options.quiet = true;
  EXPECT_THROW(ExportDatabase(options, original, out), InputError);
  EXPECT_TRUE(fs::exists(out / "keep.json"));  // nothing of the user's is touched
  options.sequences = {"nope"};
  fs::remove_all(out);
  EXPECT_THROW(ExportDatabase(options, original, out), InputError);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace vbc
