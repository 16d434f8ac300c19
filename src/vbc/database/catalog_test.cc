#include "vbc/database/catalog.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

#include <fmt/ranges.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/database/database_test_util.h"
#include "vbc/database/db_info.h"
#include "vbc/database/sqlite.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;
using testing::FreshDatabaseDir;
using testing::TestFrame;
using testing::TestOptions;
using testing::TestSequence;

double MaxDiff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

void ExpectPoseEq(const FramePose& a, const FramePose& b) {
  for (int j = 0; j < kNumCanonicalJoints; ++j) EXPECT_EQ(a.joints_in_world[j], b.joints_in_world[j]);
  EXPECT_EQ(a.pose.root_translation, b.pose.root_translation);
  ASSERT_EQ(a.pose.rotations.size(), b.pose.rotations.size());
  for (size_t j = 0; j < a.pose.rotations.size(); ++j)
    EXPECT_EQ(a.pose.rotations[j].coeffs(), b.pose.rotations[j].coeffs());
}

// Every stored value of frame `input` equals what was written (PNG: pixel-exact).
void ExpectFrameStored(const Database& db, int seq, const FrameInput& input) {
  ASSERT_TRUE(db.HasFrame(seq, input.frame));
  if (input.tracked) {
    const auto tracked = db.LoadFramePose(seq, input.frame, PoseKind::kTracked);
    ASSERT_TRUE(tracked);
    ExpectPoseEq(*tracked, *input.tracked);
  } else {
    EXPECT_FALSE(db.LoadFramePose(seq, input.frame, PoseKind::kTracked));
  }
  const auto truth = db.LoadFramePose(seq, input.frame, PoseKind::kTrue);
  ASSERT_EQ(truth.has_value(), input.truth.has_value());
  if (truth) ExpectPoseEq(*truth, *input.truth);
  for (int c = 0; c < db.NumCameras(); ++c) {
    const FrameViewInput& view = input.views[c];
    const FrameViewRecord record = db.LoadFrameView(seq, input.frame, c);
    ASSERT_EQ(record.registered.has_value(), view.registered.has_value());
    if (view.registered) {
      for (int j = 0; j < kNumCanonicalJoints; ++j)
        EXPECT_EQ(record.registered->joints[j], view.registered->joints[j]);
      EXPECT_EQ(record.registered->camera_center, view.registered->camera_center);
    }
    EXPECT_EQ(record.visible_facets.num_facets, view.visible_facets.num_facets);
    EXPECT_EQ(record.visible_facets.words, view.visible_facets.words);
    EXPECT_EQ(MaxDiff(db.ReadImage(seq, input.frame, c), view.image), 0.0);
    EXPECT_EQ(MaxDiff(db.ReadMask(seq, input.frame, c), view.mask), 0.0);
  }
}

TEST(CatalogTest, CreateAndReopenRoundTripsEverything) {
  const fs::path dir = FreshDatabaseDir("catalog_roundtrip");
  const DatabaseCreateOptions options = TestOptions();
  std::vector<FrameInput> walk, run;
  {
    Database db = Database::Create(dir, options);
    EXPECT_THROW(Database::Create(dir, options), InputError);  // already a database
    const int a = db.FindOrAddSequence(TestSequence("walk", 4));
    const int b = db.FindOrAddSequence(TestSequence("run", 3));
    for (int f = 0; f < 4; ++f) walk.push_back(TestFrame(options, 1, f));
    for (int f = 0; f < 3; ++f) run.push_back(TestFrame(options, 2, f));
    for (const FrameInput& frame : walk) db.WriteFrame(a, frame);
    for (const FrameInput& frame : run) db.WriteFrame(b, frame);
    db.MarkSequenceComplete(a);
  }
  const Database db = Database::Open(dir);
  EXPECT_TRUE(db.read_only());
  EXPECT_EQ(db.format_version(), kDatabaseFormatVersion);
  ASSERT_EQ(db.NumCameras(), 3);
  for (int c = 0; c < 3; ++c)
    EXPECT_EQ(CameraToJson(db.Cameras()[c]), CameraToJson(options.cameras[c]));
  EXPECT_EQ(db.actor_name(), "test_actor");
  EXPECT_EQ(db.skeleton_joint_names(), options.skeleton_joint_names);
  EXPECT_TRUE(db.tracked());
  EXPECT_TRUE(db.HasTruePoses());
  EXPECT_EQ(db.num_facets(), 100);
  EXPECT_EQ(db.provenance(), options.provenance);

  const std::vector<SequenceInfo> sequences = db.Sequences();
  ASSERT_EQ(sequences.size(), 2u);
  EXPECT_EQ(sequences[0].name, "walk");
  EXPECT_EQ(sequences[0].motion_source, "builtin:walk");
  EXPECT_EQ(sequences[0].direction_deg, 90);
  EXPECT_EQ(sequences[0].num_frames, 4);
  EXPECT_EQ(sequences[0].fps, 30);
  EXPECT_TRUE(sequences[0].complete);
  EXPECT_FALSE(sequences[1].complete);
  EXPECT_EQ(sequences[1].provenance, Json({{"motion", "run"}}));
  EXPECT_EQ(db.FrameCount(sequences[0].id), 4);
  EXPECT_EQ(db.TotalFrameCount(), 7);
  EXPECT_EQ(db.TotalFrameViewCount(), 21);
  for (const FrameInput& frame : walk) ExpectFrameStored(db, sequences[0].id, frame);
  for (const FrameInput& frame : run) ExpectFrameStored(db, sequences[1].id, frame);

  // The bulk arrays hold the same values, ordered by (sequence, frame, camera).
  const FrameViewArrays arrays = db.LoadAllFrameViews();
  ASSERT_EQ(arrays.size(), 21u);
  EXPECT_EQ(arrays.words_per_view, 2);
  size_t i = 0;
  for (const auto& [seq, frames] : {std::pair{sequences[0].id, &walk}, {sequences[1].id, &run}}) {
    for (const FrameInput& frame : *frames) {
      for (int c = 0; c < 3; ++c, ++i) {
        EXPECT_EQ(arrays.sequence_ids[i], seq);
        EXPECT_EQ(arrays.frames[i], frame.frame);
        EXPECT_EQ(arrays.cameras[i], c);
        const RegisteredFrame& r = *frame.views[c].registered;
        for (int j = 0; j < kNumCanonicalJoints; ++j)
          for (int k = 0; k < 3; ++k) EXPECT_EQ(arrays.Joints(i)[3 * j + k], r.joints[j][k]);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(arrays.CameraCenter(i)[k], r.camera_center[k]);
        for (int w = 0; w < 2; ++w)
          EXPECT_EQ(arrays.Visibility(i)[w], frame.views[c].visible_facets.words[w]);
      }
    }
  }
}

TEST(CatalogTest, ResumeIsIdempotent) {
  const fs::path dir = FreshDatabaseDir("catalog_resume");
  const DatabaseCreateOptions options = TestOptions();
  {
    Database db = Database::OpenOrCreate(dir, options);
    const int seq = db.FindOrAddSequence(TestSequence("walk"));
    for (int f = 0; f < 4; ++f) db.WriteFrame(seq, TestFrame(options, 1, f));
  }
  {
    // A rerun finds the sequence and its frames, skips them and writes the rest.
    Database db = Database::OpenOrCreate(dir, options);
    const int seq = db.FindOrAddSequence(TestSequence("walk"));
    EXPECT_EQ(db.FindOrAddSequence(TestSequence("walk")), seq);
    EXPECT_EQ(db.CompletedFrames(seq), (std::vector<int>{0, 1, 2, 3}));
    EXPECT_THROW(db.MarkSequenceComplete(seq), InputError);  // 4 of 6 frames
    for (int f = 0; f < 6; ++f) {
      if (!db.HasFrame(seq, f)) db.WriteFrame(seq, TestFrame(options, 1, f));
    }
    // Writing frames again replaces them: still one copy.
    for (int f = 0; f < 6; ++f) db.WriteFrame(seq, TestFrame(options, 1, f));
    db.MarkSequenceComplete(seq);
    db.MarkSequenceComplete(seq);
    EXPECT_EQ(db.Sequences().size(), 1u);
    EXPECT_EQ(db.TotalFrameCount(), 6);
    EXPECT_EQ(db.TotalFrameViewCount(), 18);
    // A sequence of the same name with other settings is refused, naming the field.
    SequenceInfo other = TestSequence("walk");
    other.num_frames = 7;
    try {
      db.FindOrAddSequence(other);
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("num_frames"), std::string::npos) << e.what();
    }
  }
  // A rerun with other cameras is refused.
  DatabaseCreateOptions moved = options;
  moved.cameras[1].cx += 1;
  EXPECT_THROW(Database::OpenOrCreate(dir, moved), InputError);
  const Database db = Database::Open(dir);
  for (int f = 0; f < 6; ++f) ExpectFrameStored(db, 1, TestFrame(options, 1, f));
}

TEST(CatalogTest, BadFramesAreRefusedBeforeAnythingIsWritten) {
  const fs::path dir = FreshDatabaseDir("catalog_bad_frames");
  const DatabaseCreateOptions options = TestOptions();
  Database db = Database::Create(dir, options);
  const int seq = db.FindOrAddSequence(TestSequence("walk"));
  FrameInput frame = TestFrame(options, 1, 0);
  frame.views.pop_back();
  EXPECT_THROW(db.WriteFrame(seq, frame), InputError);
  frame = TestFrame(options, 1, 0);
  frame.tracked.reset();
  EXPECT_THROW(db.WriteFrame(seq, frame), InputError);
  frame = TestFrame(options, 1, 0);
  frame.views[2].mask = cv::Mat(10, 10, CV_8UC1);
  EXPECT_THROW(db.WriteFrame(seq, frame), InputError);
  frame = TestFrame(options, 1, 0);
  frame.views[1].visible_facets = FacetBitset(99);
  EXPECT_THROW(db.WriteFrame(seq, frame), InputError);
  frame = TestFrame(options, 1, 9);  // past num_frames
  EXPECT_THROW(db.WriteFrame(seq, frame), InputError);
  EXPECT_EQ(db.TotalFrameCount(), 0);
  EXPECT_FALSE(fs::exists(dir / "images"));
  EXPECT_THROW(db.FindOrAddSequence(TestSequence("../escape")), InputError);
}

TEST(CatalogTest, ReadOnlyAndSingleWriter) {
  const fs::path dir = FreshDatabaseDir("catalog_lock");
  const DatabaseCreateOptions options = TestOptions();
  {
    Database writer = Database::Create(dir, options);
    EXPECT_THROW(Database::Open(dir, /*read_only=*/false), InputError);
    const Database reader = Database::Open(dir);  // readers are always welcome
    EXPECT_EQ(reader.NumCameras(), 3);
  }
  Database reader = Database::Open(dir);
  EXPECT_THROW(reader.FindOrAddSequence(TestSequence("walk")), InputError);
  EXPECT_THROW(Database::Open(dir / "nowhere"), InputError);
  EXPECT_THROW(Database::Open(testing::TempDir("catalog_empty_folder")), InputError);
}

// A batch that throws before Commit leaves nothing behind in the catalog.
TEST(CatalogTest, ExceptionInsideATransactionRollsBack) {
  const fs::path dir = FreshDatabaseDir("catalog_rollback");
  const DatabaseCreateOptions options = TestOptions();
  {
    Database db = Database::Create(dir, options);
    const int seq = db.FindOrAddSequence(TestSequence("walk"));
    db.WriteFrame(seq, TestFrame(options, 1, 0));
    try {
      Database::Transaction batch(&db);
      db.WriteFrame(seq, TestFrame(options, 1, 1));
      db.WriteFrame(seq, TestFrame(options, 1, 2));
      FrameInput broken = TestFrame(options, 1, 3);
      broken.views[1].image = cv::Mat();  // fails validation in the middle of the batch
      db.WriteFrame(seq, broken);
      batch.Commit();
      FAIL();
    } catch (const InputError&) {
    }
    EXPECT_EQ(db.CompletedFrames(seq), std::vector<int>{0});
    {
      Database::Transaction batch(&db);
      db.WriteFrame(seq, TestFrame(options, 1, 1));
      batch.Commit();
    }
  }
  const Database db = Database::Open(dir);
  EXPECT_EQ(db.CompletedFrames(1), (std::vector<int>{0, 1}));
  EXPECT_EQ(db.TotalFrameViewCount(), 6);
}

// The child writes frames until it is SIGKILLed at a random moment; the catalog then holds only
// whole frames, verify passes, and a resumed run gives the same content as an uninterrupted one.
TEST(CatalogTest, SigkillMidWriteLeavesNothingPartial) {
  const DatabaseCreateOptions options = TestOptions();
  const int num_frames = 120;
  const fs::path reference_dir = FreshDatabaseDir("catalog_kill_reference");
  const auto start = std::chrono::steady_clock::now();
  {
    Database db = Database::Create(reference_dir, options);
    const int seq = db.FindOrAddSequence(TestSequence("walk", num_frames));
    for (int f = 0; f < num_frames; ++f) db.WriteFrame(seq, TestFrame(options, 5, f));
    db.MarkSequenceComplete(seq);
  }
  // The kills come after 5-30% of the uninterrupted write's time, so that the first two always
  // interrupt the writer however fast the machine (a fixed 20-80 ms let a fast one finish).
  const double write_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count();
  const fs::path dir = FreshDatabaseDir("catalog_kill");
  {
    Database db = Database::Create(dir, options);  // created and closed
    testing::AttachTestActor(&db);
  }
  std::mt19937 rng(11);
  int killed = 0;
  std::vector<int> stored_after_kill;
  for (int attempt = 0; attempt < 6; ++attempt) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        Database db = Database::OpenOrCreate(dir, options);
        const int seq = db.FindOrAddSequence(TestSequence("walk", num_frames));
        for (int f = 0; f < num_frames; ++f) {
          if (!db.HasFrame(seq, f)) db.WriteFrame(seq, TestFrame(options, 5, f));
        }
      } catch (...) {
        _exit(3);
      }
      _exit(0);
    }
    const double fraction = std::uniform_real_distribution<double>(0.05, 0.30)(rng);
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(fraction * write_us)));
    kill(child, SIGKILL);
    int status = 0;
    waitpid(child, &status, 0);
    if (WIFEXITED(status)) EXPECT_EQ(WEXITSTATUS(status), 0);
    killed += WIFSIGNALED(status);
    stored_after_kill.push_back(static_cast<int>(Database::Open(dir).TotalFrameCount()));
    // Nothing partial: each stored frame has all its views and files; verify reports only the
    // interrupted write (the sequence incomplete, the files of the frame whose rows never came).
    const VerifyReport report = VerifyDatabase(dir);
    for (const VerifyProblem& p : report.problems) {
      EXPECT_TRUE(p.what.find("is incomplete") != std::string::npos ||
                  p.what.find("the catalog does not list") != std::string::npos)
          << p.file << ": " << p.what;
    }
  }
  // The kills did interrupt the writer.
  EXPECT_GE(killed, 2) << fmt::format("frames after each kill: {}", fmt::join(stored_after_kill, " "));
  {
    Database db = Database::OpenOrCreate(dir, options);  // also removes temporary files
    const int seq = db.FindOrAddSequence(TestSequence("walk", num_frames));
    const int already = db.FrameCount(seq);
    RecordProperty("frames_after_kills", fmt::format("{}", fmt::join(stored_after_kill, " ")));
    SCOPED_TRACE(fmt::format("{} frames were stored before the resume", already));
    for (int f = 0; f < num_frames; ++f) {
      if (!db.HasFrame(seq, f)) db.WriteFrame(seq, TestFrame(options, 5, f));
    }
    db.MarkSequenceComplete(seq);
  }
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    EXPECT_EQ(it->path().filename().string().find(".tmp"), std::string::npos) << it->path();
  }
  const Database db = Database::Open(dir);
  const Database reference = Database::Open(reference_dir);
  EXPECT_EQ(db.TotalFrameCount(), reference.TotalFrameCount());
  EXPECT_EQ(db.TotalFrameViewCount(), reference.TotalFrameViewCount());
  for (int f = 0; f < num_frames; ++f) ExpectFrameStored(db, 1, TestFrame(options, 5, f));
  EXPECT_TRUE(VerifyDatabase(dir).ok());
}

// Nine processes open or create one database at the same moment, as nine `vbc studio capture`
// runs on one folder: one writes, every other gets the lock message (before, a creator renamed
// its catalog over the one another had open, and a writer's cleanup removed the catalog another
// was still building: "SQLite ... disk I/O error").
TEST(CatalogTest, SimultaneousWritersGetTheLockMessage) {
  const DatabaseCreateOptions options = TestOptions();
  for (int round = 0; round < 4; ++round) {
    const fs::path dir = FreshDatabaseDir(fmt::format("catalog_simultaneous{}", round));
    const fs::path report_dir = FreshDatabaseDir(fmt::format("catalog_simultaneous_report{}", round));
    fs::create_directories(report_dir);
    std::vector<pid_t> children;
    for (int k = 0; k < 9; ++k) {
      const pid_t child = fork();
      ASSERT_GE(child, 0);
      if (child == 0) {
        int code = 0;
        std::string message;
        try {
          Database db = fs::exists(dir / kCatalogFileName) ? Database::Open(dir, /*read_only=*/false)
                                                           : Database::Create(dir, options);
          db.FindOrAddSequence(TestSequence(fmt::format("walk{}", k)));
          std::this_thread::sleep_for(std::chrono::milliseconds(300));
        } catch (const std::exception& e) {
          message = e.what();
          code = message.find("being written by another process") != std::string::npos ? 2 : 3;
        }
        if (code == 3) {
          FILE* f = fopen((report_dir / fmt::format("child{}.txt", k)).c_str(), "w");
          if (f) fputs(message.c_str(), f), fclose(f);
        }
        _exit(code);
      }
      children.push_back(child);
    }
    int writers = 0, locked = 0;
    for (const pid_t child : children) {
      int status = 0;
      waitpid(child, &status, 0);
      ASSERT_TRUE(WIFEXITED(status));
      writers += WEXITSTATUS(status) == 0;
      locked += WEXITSTATUS(status) == 2;
    }
    std::string others;
    for (const auto& entry : fs::directory_iterator(report_dir))
      others += entry.path().filename().string() + ": " +
                std::string(std::istreambuf_iterator<char>(std::ifstream(entry.path()).rdbuf()), {}) + "\n";
    EXPECT_EQ(writers + locked, 9) << "round " << round << ":\n" << others;
    EXPECT_GE(writers, 1);
    // Every writer's sequence is in the one catalog.
    const Database db = Database::Open(dir);
    EXPECT_EQ(static_cast<int>(db.Sequences().size()), writers) << "round " << round;
  }
}

TEST(CatalogTest, NewerFormatVersionIsRefused) {
  const fs::path dir = FreshDatabaseDir("catalog_newer");
  Database::Create(dir, TestOptions());
  {
    SqliteConnection sql((dir / kCatalogFileName).string(), false);
    sql.Exec("UPDATE format_version SET version = 7");
  }
  try {
    Database::Open(dir);
    FAIL();
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(dir.string()), std::string::npos) << message;
    EXPECT_NE(message.find("version 7"), std::string::npos) << message;
    EXPECT_NE(message.find("version 1"), std::string::npos) << message;
  }
}

TEST(CatalogTest, UntrackedDatabaseIsValid) {
  const fs::path dir = FreshDatabaseDir("catalog_untracked");
  const DatabaseCreateOptions options = TestOptions(/*tracked=*/false, /*num_facets=*/0);
  {
    Database db = Database::Create(dir, options);
    const int seq = db.FindOrAddSequence(TestSequence("import", 2));
    for (int f = 0; f < 2; ++f) db.WriteFrame(seq, TestFrame(options, 3, f));
    db.MarkSequenceComplete(seq);
  }
  const Database db = Database::Open(dir);
  EXPECT_FALSE(db.tracked());
  EXPECT_FALSE(db.HasTruePoses());
  for (int f = 0; f < 2; ++f) ExpectFrameStored(db, 1, TestFrame(options, 3, f));
  EXPECT_THROW(db.LoadAllFrameViews(), InputError);
  EXPECT_FALSE(DatabaseInfoJson(db)["tracked"].get<bool>());
  EXPECT_TRUE(VerifyDatabase(dir).ok()) << VerifyDatabase(dir).ToText();
}

// Smooth frames (H.264 is lossy; noise would not survive it).
FrameInput SmoothFrame(const DatabaseCreateOptions& options, int frame) {
  FrameInput input = TestFrame(options, 4, frame);
  for (FrameViewInput& view : input.views) {
    cv::Mat image(view.image.rows, view.image.cols, CV_8UC3);
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x)
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(3 * x + 5 * frame, 4 * y, 128);
    view.image = image;
  }
  return input;
}

TEST(CatalogTest, Mp4DatabaseFinalizesVideosOnCompletionAndRestartsIncompleteSequences) {
  const fs::path dir = FreshDatabaseDir("catalog_mp4");
  DatabaseCreateOptions options = TestOptions(true, 100, ImageFormat::kMp4);
  options.cameras[2].width = 63;  // odd: padded for H.264 and cropped back
  options.cameras[2].cx = 31;
  {
    Database db = Database::Create(dir, options);
    testing::AttachTestActor(&db);
    const int a = db.FindOrAddSequence(TestSequence("walk", 5));
    for (int f = 0; f < 5; ++f) db.WriteFrame(a, SmoothFrame(options, f));
    db.MarkSequenceComplete(a);
    const int b = db.FindOrAddSequence(TestSequence("run", 5));
    for (int f = 0; f < 3; ++f) db.WriteFrame(b, SmoothFrame(options, f));
    // Interrupted here: "run" has 3 frames and only partial videos.
  }
  {
    Database db = Database::OpenOrCreate(dir, options);
    EXPECT_EQ(db.FrameCount(2), 3);  // rows are there until the sequence is taken up again
    const int b = db.FindOrAddSequence(TestSequence("run", 5));
    EXPECT_TRUE(db.CompletedFrames(b).empty());  // restarted from frame 0
    for (int f = 0; f < 5; ++f) db.WriteFrame(b, SmoothFrame(options, f));
    db.MarkSequenceComplete(b);
  }
  const Database db = Database::Open(dir);
  for (int seq : {1, 2}) {
    for (int f : {4, 0, 2, 3, 1}) {
      const FrameInput expected = SmoothFrame(options, f);
      for (int c = 0; c < 3; ++c) {
        const cv::Mat image = db.ReadImage(seq, f, c);
        ASSERT_EQ(image.size(), expected.views[c].image.size());
        EXPECT_GT(cv::PSNR(image, expected.views[c].image), 30.0) << seq << " " << f << " " << c;
        EXPECT_EQ(MaxDiff(db.ReadMask(seq, f, c), expected.views[c].mask), 0.0);
      }
    }
  }
  const VerifyReport report = VerifyDatabase(dir);
  EXPECT_TRUE(report.ok()) << report.ToText();
}

}  // namespace
}  // namespace vbc
