#include "vbc/eval/frame_sequence.h"

#include <gtest/gtest.h>

#include "vbc/eval/eval_test_util.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using testing::ActorMask;
using testing::TempDir;
using testing::TexturedImage;
using testing::WriteRgbaFrames;

const cv::Size kSize(48, 36);

std::vector<EvalFrame> Frames(int n, cv::Size size = kSize) {
  std::vector<EvalFrame> frames;
  for (int i = 0; i < n; ++i) frames.push_back({TexturedImage(100 + i, size), ActorMask(size)});
  return frames;
}

// Runs `f`, expects an InputError whose message contains every string of `parts`.
template <typename F>
void ExpectInputError(F f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "no exception";
  } catch (const InputError& e) {
    for (const std::string& part : parts) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "'" << e.what() << "' does not name '" << part << "'";
    }
  }
}

TEST(FrameSequenceTest, RgbaFramesGiveColourAndAlphaMask) {
  const fs::path dir = TempDir("eval_seq_rgba") / "seq";
  const std::vector<EvalFrame> frames = Frames(3);
  WriteRgbaFrames(dir, frames);
  const FrameSequence sequence = OpenFrameSequence(dir);
  ASSERT_EQ(sequence.num_frames(), 3);
  EXPECT_EQ(sequence.size, kSize);
  EXPECT_TRUE(sequence.mask_files.empty());
  for (int i = 0; i < 3; ++i) {
    const EvalFrame frame = LoadFrame(sequence, i);
    EXPECT_EQ(cv::norm(frame.bgr, frames[i].bgr, cv::NORM_INF), 0);
    EXPECT_EQ(cv::norm(frame.mask, frames[i].mask, cv::NORM_INF), 0);
  }
}

TEST(FrameSequenceTest, MasksFolderOrWholeImageForRgbFrames) {
  const fs::path dir = TempDir("eval_seq_rgb") / "seq";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Any sorted *.png names; RGB without masks: the whole image is foreground.
  cv::imwrite((dir / "b.png").string(), TexturedImage(1, kSize));
  cv::imwrite((dir / "a.png").string(), TexturedImage(2, kSize));
  FrameSequence sequence = OpenFrameSequence(dir);
  ASSERT_EQ(sequence.num_frames(), 2);
  EXPECT_EQ(sequence.frame_files[0].filename(), "a.png");
  EXPECT_EQ(cv::countNonZero(LoadFrame(sequence, 0).mask), kSize.area());
  // With masks/: the mask files decide (> 127).
  fs::create_directories(dir / "masks");
  cv::Mat mask(kSize, CV_8UC1, cv::Scalar(100));
  mask(cv::Rect(0, 0, 10, 10)) = 200;
  cv::imwrite((dir / "masks" / "a.png").string(), mask);
  cv::imwrite((dir / "masks" / "b.png").string(), mask);
  sequence = OpenFrameSequence(dir);
  EXPECT_EQ(sequence.mask_files.size(), 2u);
  EXPECT_EQ(cv::countNonZero(LoadFrame(sequence, 1).mask), 100);
  // A masks/ folder with the wrong count.
  fs::remove(dir / "masks" / "b.png");
  ExpectInputError([&] { OpenFrameSequence(dir); }, {(dir / "masks").string(), "1 masks for 2"});
}

TEST(FrameSequenceTest, MissingOrEmptyFolderIsInputError) {
  const fs::path missing = TempDir("eval_seq_missing") / "nothing_here";
  fs::remove_all(missing);
  ExpectInputError([&] { OpenFrameSequence(missing); }, {missing.string(), "does not exist"});
  const fs::path empty = TempDir("eval_seq_empty") / "empty";
  fs::create_directories(empty);
  WriteBytesAtomically(empty / "notes.txt", "not a frame");
  ExpectInputError([&] { OpenFrameSequence(empty); }, {empty.string(), "no frames"});
}

TEST(FrameSequenceTest, UndecodableOrResizedFrameNamesTheFile) {
  const fs::path dir = TempDir("eval_seq_bad") / "seq";
  WriteRgbaFrames(dir, Frames(3));
  WriteBytesAtomically(dir / "frame_000001.png", "this is not a PNG");
  const FrameSequence sequence = OpenFrameSequence(dir);
  ExpectInputError([&] { LoadFrame(sequence, 1); },
                   {(dir / "frame_000001.png").string(), "cannot decode"});
  cv::imwrite((dir / "frame_000002.png").string(), TexturedImage(3, cv::Size(40, 36)));
  ExpectInputError([&] { LoadFrame(sequence, 2); },
                   {(dir / "frame_000002.png").string(), "40x36", "48x36"});
}

TEST(FrameSequenceTest, MismatchedCountsOrSizesNameBothFolders) {
  const fs::path root = TempDir("eval_seq_mismatch");
  WriteRgbaFrames(root / "truth", Frames(3));
  WriteRgbaFrames(root / "short", Frames(2));
  WriteRgbaFrames(root / "small", Frames(3, cv::Size(32, 24)));
  const FrameSequence truth = OpenFrameSequence(root / "truth");
  ExpectInputError([&] { CheckSequencesMatch(OpenFrameSequence(root / "short"), truth); },
                   {(root / "short").string(), (root / "truth").string(), "2 frames", "has 3"});
  ExpectInputError([&] { CheckSequencesMatch(OpenFrameSequence(root / "small"), truth); },
                   {(root / "small").string(), (root / "truth").string(), "32x24", "48x36"});
}

// After a kill -9 of synth or studio render, the atomic writer's hidden temporaries survived and
// eval/compare counted them as frames (issue 26).
TEST(FrameSequenceTest, HiddenTemporaryFilesAreNotFrames) {
  const fs::path dir = TempDir("eval_seq_hidden") / "seq";
  WriteRgbaFrames(dir, Frames(2));
  cv::imwrite((dir / ".frame_000005.tmp28308-10.png").string(), TexturedImage(7, kSize));
  fs::create_directories(dir / "masks");
  for (const char* name : {"frame_000000.png", "frame_000001.png", ".frame_000001.tmp1-2.png"})
    cv::imwrite((dir / "masks" / name).string(), ActorMask(kSize));
  const FrameSequence sequence = OpenFrameSequence(dir);
  EXPECT_EQ(sequence.num_frames(), 2);
  EXPECT_EQ(sequence.mask_files.size(), 2u);
}

// `vbc eval` scored a synth folder holding the frames of an earlier, longer run beside a new
// summary.json without a word, and an interrupted run's half result (issue 26).
TEST(FrameSequenceTest, MixedOrUnfinishedResultIsInputError) {
  const fs::path dir = TempDir("eval_seq_mixed") / "seq";
  WriteRgbaFrames(dir, Frames(3));
  WriteBytesAtomically(dir / "summary.json", R"({"written_by": "vbc synth", "mode": "full", "frames": 2})");
  ExpectInputError([&] { OpenFrameSequence(dir); }, {dir.string(), "3 frames", "lists 2", "--overwrite"});
  WriteBytesAtomically(dir / "summary.json", R"({"written_by": "vbc synth", "mode": "full", "frames": 3})");
  EXPECT_EQ(OpenFrameSequence(dir).num_frames(), 3);
  WriteBytesAtomically(dir / ".vbc-unfinished", "vbc synth\n");
  ExpectInputError([&] { OpenFrameSequence(dir); }, {dir.string(), "unfinished result of vbc synth"});
}

}  // namespace
}  // namespace vbc
