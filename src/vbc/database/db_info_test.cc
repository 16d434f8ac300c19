#include "vbc/database/db_info.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "vbc/database/database_test_util.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/exception.h"
#include "vbc/util/sha256.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;
using testing::FreshDatabaseDir;
using testing::TestFrame;
using testing::TestOptions;
using testing::TestSequence;

// Two sequences: "walk" complete with 3 frames, "run" of 4 frames, complete or with 2 stored (an
// interrupted capture); with its actor file unless `with_actor` is false (a database made before
// vbc recorded the actor's digest, and without the file).
fs::path MakeDatabase(const std::string& name, bool run_complete = true, bool with_actor = true) {
  const fs::path dir = FreshDatabaseDir(name);
  const DatabaseCreateOptions options = TestOptions();
  Database db = Database::Create(dir, options);
  if (with_actor) testing::AttachTestActor(&db);
  const int walk = db.FindOrAddSequence(TestSequence("walk", 3));
  for (int f = 0; f < 3; ++f) db.WriteFrame(walk, TestFrame(options, 1, f));
  db.MarkSequenceComplete(walk);
  const int run = db.FindOrAddSequence(TestSequence("run", 4));
  for (int f = 0; f < (run_complete ? 4 : 2); ++f) db.WriteFrame(run, TestFrame(options, 2, f));
  if (run_complete) db.MarkSequenceComplete(run);
  return dir;
}

bool HasProblem(const VerifyReport& report, const std::string& file_part,
                const std::string& what_part) {
  for (const VerifyProblem& p : report.problems) {
    if ((p.file + " " + p.what).find(file_part) != std::string::npos &&
        (p.file + " " + p.what).find(what_part) != std::string::npos)
      return true;
  }
  return false;
}

TEST(DbInfoTest, JsonHasTheCounts) {
  const fs::path dir = MakeDatabase("db_info_json", /*run_complete=*/false);
  const Database db = Database::Open(dir);
  const Json info = DatabaseInfoJson(db);
  EXPECT_EQ(info["cameras"], 3);
  EXPECT_EQ(info["sequences"], 2);
  EXPECT_EQ(info["complete_sequences"], 1);
  EXPECT_EQ(info["frames"], 5);
  EXPECT_EQ(info["images"], 15);
  EXPECT_EQ(info["tracked"], true);
  EXPECT_EQ(info["true_poses"], true);
  EXPECT_EQ(info["format_version"], kDatabaseFormatVersion);
  EXPECT_EQ(info["image_format"], "png");
  ASSERT_EQ(info["sequence_list"].size(), 2u);
  EXPECT_EQ(info["sequence_list"][1]["name"], "run");
  EXPECT_EQ(info["sequence_list"][1]["frames_stored"], 2);
  EXPECT_EQ(info["sequence_list"][1]["complete"], false);
  const std::string text = DatabaseInfoText(db);
  EXPECT_NE(text.find("walk"), std::string::npos) << text;
  EXPECT_NE(text.find("(incomplete)"), std::string::npos) << text;
}

TEST(DbInfoTest, VerifyPassesOnAGoodDatabase) {
  const fs::path dir = MakeDatabase("db_verify_good");
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_TRUE(report.ok()) << report.ToText();
  EXPECT_EQ(report.frame_views_checked, 21);
  EXPECT_EQ(report.files_checked, 42);
  EXPECT_TRUE(report.ToJson()["ok"].get<bool>());
}

TEST(DbInfoTest, MissingAndUndecodableImagesAreReportedAndThrow) {
  const fs::path dir = MakeDatabase("db_verify_bad_images");
  fs::remove(dir / "images/walk/c1/000002.png");
  { std::ofstream(dir / "masks/run/c0/000001.png", std::ios::trunc) << "garbage bytes, not a PNG"; }
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_FALSE(report.ok());
  EXPECT_EQ(report.num_problems, 2) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "images/walk/c1/000002.png", "missing")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "masks/run/c0/000001.png", "decoded")) << report.ToText();

  const Database db = Database::Open(dir);
  try {
    db.ReadImage(1, 2, 1);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("images/walk/c1/000002.png"), std::string::npos);
  }
  try {
    db.ReadMask(2, 1, 0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("masks/run/c0/000001.png"), std::string::npos);
  }
}

TEST(DbInfoTest, VerifyChecksThePlates) {
  const fs::path dir = MakeDatabase("db_verify_plates");
  {
    Database db = Database::Open(dir, /*read_only=*/false);
    for (int c = 0; c < db.NumCameras(); ++c)
      db.WritePlate(c, cv::Mat(db.Cameras()[c].height, db.Cameras()[c].width, CV_8UC3, cv::Scalar(1, 2, 3)));
  }
  EXPECT_TRUE(VerifyDatabase(dir).ok());
  cv::imwrite((dir / "plates/c1.png").string(), cv::Mat(5, 7, CV_8UC3, cv::Scalar::all(9)));
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_EQ(report.num_problems, 1) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "plates/c1.png", "")) << report.ToText();
}

// `db verify` said OK when a sequences row was missing: its frames were no longer checked at all
// (issue 26).
TEST(DbInfoTest, VerifyFindsRowsThatReferToNoRow) {
  const fs::path dir = MakeDatabase("db_verify_dangling");
  {
    SqliteConnection sql((dir / kCatalogFileName).string(), false);
    sql.Exec("DELETE FROM sequences WHERE sequence_id = 1");
  }
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_FALSE(report.ok());
  EXPECT_TRUE(HasProblem(report, "catalog", "frames row(s) of no sequence")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "catalog", "true_poses row(s) of no sequence")) << report.ToText();
}

// `db verify` said OK on a half-imported database (issue 26): an incomplete sequence is a problem,
// and so are the files of a frame whose rows a kill kept from the catalog.
TEST(DbInfoTest, VerifyFindsIncompleteSequencesAndFilesTheCatalogDoesNotList) {
  const fs::path dir = MakeDatabase("db_verify_incomplete", /*run_complete=*/false);
  cv::imwrite((dir / "images/run/c0/000002.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(5)));
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_TRUE(HasProblem(report, "sequence 'run'", "is incomplete (2 of 4 frames stored)")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "images", "1 file(s) the catalog does not list (e.g.")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "", "images/run/c0/000002.png")) << report.ToText();
  EXPECT_EQ(report.num_problems, 2) << report.ToText();
}

// `db verify` said OK without actor.glb (issue 26): a database that records its actor's digest
// needs the file, with that digest; one made before vbc recorded it needs the file when tracked.
TEST(DbInfoTest, VerifyChecksTheActorFile) {
  const fs::path dir = MakeDatabase("db_verify_actor", /*run_complete=*/true, /*with_actor=*/false);
  VerifyReport before_digests = VerifyDatabase(dir);
  EXPECT_EQ(before_digests.num_problems, 1) << before_digests.ToText();
  EXPECT_TRUE(HasProblem(before_digests, "actor.glb", "the database is tracked")) << before_digests.ToText();
  // Untracked (images, masks and calibration only), it needs no actor.
  {
    const fs::path untracked = FreshDatabaseDir("db_verify_actor_untracked");
    const DatabaseCreateOptions options = TestOptions(/*tracked=*/false);
    Database db = Database::Create(untracked, options);
    const int walk = db.FindOrAddSequence(TestSequence("walk", 2));
    for (int f = 0; f < 2; ++f) db.WriteFrame(walk, TestFrame(options, 1, f));
    db.MarkSequenceComplete(walk);
    EXPECT_TRUE(VerifyDatabase(untracked).ok()) << VerifyDatabase(untracked).ToText();
  }
  { std::ofstream(dir / kDatabaseActorFileName, std::ios::binary) << "the actor's bytes"; }
  EXPECT_TRUE(VerifyDatabase(dir).ok()) << "no digest recorded, the file present";
  {
    std::ofstream(dir / kDatabaseActorFileName, std::ios::binary) << "the actor's bytes";
    Database db = Database::Open(dir, /*read_only=*/false);
    db.RecordActorDigest(Sha256Hex("the actor's bytes"));
  }
  EXPECT_EQ(Database::Open(dir).actor_digest(), Sha256Hex("the actor's bytes"));
  EXPECT_TRUE(VerifyDatabase(dir).ok()) << VerifyDatabase(dir).ToText();
  { std::ofstream(dir / kDatabaseActorFileName, std::ios::binary) << "another actor"; }
  VerifyReport report = VerifyDatabase(dir);
  EXPECT_EQ(report.num_problems, 1) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "actor.glb", "is not the catalog's")) << report.ToText();
  fs::remove(dir / kDatabaseActorFileName);
  report = VerifyDatabase(dir);
  EXPECT_EQ(report.num_problems, 1) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "actor.glb", "actor file is missing")) << report.ToText();
}

// Rows of the tables `vbc track` and `vbc db segment` write are checked too.
TEST(DbInfoTest, VerifyChecksTheReferencesOfEveryTable) {
  const fs::path dir = MakeDatabase("db_verify_every_table");
  {
    Database db = Database::Open(dir, /*read_only=*/false);
    db.WriteSegmentation(1, Json{{"method", "test"}});
  }
  EXPECT_TRUE(VerifyDatabase(dir).ok());
  {
    SqliteConnection sql((dir / kCatalogFileName).string(), false);
    sql.Exec("INSERT INTO segmentation_sequences (sequence_id, summary) VALUES (9, '{}')");
    sql.Exec("CREATE TABLE IF NOT EXISTS tracking_frames (sequence_id INTEGER NOT NULL, frame_index INTEGER NOT NULL, "
             "residual REAL NOT NULL, confidence REAL NOT NULL, status TEXT NOT NULL, "
             "PRIMARY KEY (sequence_id, frame_index)) WITHOUT ROWID");
    sql.Exec("INSERT INTO tracking_frames VALUES (1, 7, 0, 1, 'tracked')");
  }
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_TRUE(HasProblem(report, "catalog", "1 segmentation_sequences row(s) of no sequence")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "catalog", "1 tracking_frames row(s) of no frame")) << report.ToText();
  EXPECT_EQ(report.num_problems, 2) << report.ToText();
}

TEST(DbInfoTest, VerifyFindsWrongSizesBrokenBlobsAndNaN) {
  const fs::path dir = MakeDatabase("db_verify_blobs");
  {
    // An image of the wrong size, a truncated visibility blob, a NaN camera centre, a lost view.
    cv::Mat small(10, 10, CV_8UC3, cv::Scalar::all(7));
    std::vector<uchar> png;
    cv::imencode(".png", small, png);
    std::ofstream(dir / "images/walk/c2/000000.png", std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(png.data()), png.size());
    SqliteConnection sql((dir / kCatalogFileName).string(), false);
    sql.Exec("UPDATE frame_views SET visibility = x'0102' WHERE sequence_id = 1 AND "
             "frame_index = 1 AND camera_index = 0");
    const float nan3[3] = {NAN, 0, 0};
    sql.Prepare("UPDATE frame_views SET registered_camera_center = ? WHERE sequence_id = 2 AND "
                "frame_index = 0 AND camera_index = 2")
        .BindBlob(1, std::string_view(reinterpret_cast<const char*>(nan3), sizeof(nan3)))
        .Run();
    sql.Exec("DELETE FROM frame_views WHERE sequence_id = 2 AND frame_index = 1 AND "
             "camera_index = 1");
  }
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_TRUE(HasProblem(report, "images/walk/c2/000000.png", "10x10")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "sequence 1 frame 1 camera 0", "visibility")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "camera 'c2'", "not finite")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "frame 1 camera 1", "no such frame-view")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "catalog", "20 frame-views for 7 frames")) << report.ToText();
  // The lost view's image and mask are files the catalog no longer lists.
  EXPECT_TRUE(HasProblem(report, "images", "1 file(s) the catalog does not list")) << report.ToText();
  EXPECT_TRUE(HasProblem(report, "masks", "1 file(s) the catalog does not list")) << report.ToText();
  EXPECT_EQ(report.num_problems, 7) << report.ToText();
}

TEST(DbInfoTest, VerifyReportsANewerFormatVersion) {
  const fs::path dir = MakeDatabase("db_verify_newer");
  {
    SqliteConnection sql((dir / kCatalogFileName).string(), false);
    sql.Exec("UPDATE format_version SET version = 2");
  }
  const VerifyReport report = VerifyDatabase(dir);
  ASSERT_EQ(report.num_problems, 1);
  EXPECT_NE(report.problems[0].what.find("newer"), std::string::npos) << report.ToText();
  EXPECT_FALSE(VerifyDatabase(dir / "missing").ok());
}

}  // namespace
}  // namespace vbc
