#include "vbc/util/output_folder.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/util/atomic_file.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

void Touch(const fs::path& path, const std::string& text = "x") {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

fs::path FreshDir(const std::string& name) {
  const fs::path dir = testing::TempDir("output_folder") / name;
  fs::remove_all(dir);
  return dir;
}

OutputFolderOptions SynthLike() {
  OutputFolderOptions o;
  o.command = "vbc synth";
  o.subfolders = {"debug"};
  return o;
}

// An earlier synth result: 3 frames, a video, a summary, a debug layer, a temporary of a killed
// write, and a plan.json that is not the result's.
void WriteEarlierResult(const fs::path& dir) {
  for (int i = 0; i < 3; ++i) Touch(dir / fmt::format("frame_{:06d}.png", i));
  Touch(dir / "video.mp4");
  WriteJsonFile(dir / "summary.json", Json{{"written_by", "vbc synth"}, {"frames", 3}});
  Touch(dir / "debug" / "sources_000000.png");
  Touch(dir / ".frame_000005.tmp28308-10.png");
  Touch(dir / "plan.json", "{}");
}

TEST(OutputFolder, TemporaryNamesAreTheAtomicWritersOnes) {
  EXPECT_TRUE(IsAtomicTemporaryName(".frame_000005.tmp28308-10.png"));
  EXPECT_TRUE(IsAtomicTemporaryName(".video.tmp1-0.mp4"));
  EXPECT_TRUE(IsAtomicTemporaryName("..vbc-unfinished.tmp7-3"));
  EXPECT_FALSE(IsAtomicTemporaryName("frame_000005.png"));
  EXPECT_FALSE(IsAtomicTemporaryName(".hidden.png"));
  EXPECT_FALSE(IsAtomicTemporaryName("a.tmp1-2.png"));
}

TEST(OutputFolder, NewFolderIsCreatedAndMarkedUnfinishedUntilFinished) {
  const fs::path dir = FreshDir("new");
  PrepareOutputFolder(SynthLike(), dir);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_NE(testing::InputErrorMessage([&] { CheckCompleteResult(dir, 0); }).find("unfinished"), std::string::npos);
  FinishOutputFolder(dir);
  EXPECT_FALSE(fs::exists(dir / kUnfinishedMarker));
  EXPECT_NO_THROW(CheckCompleteResult(dir, 0));
}

// Outputs that mix (issue 26): a rerun into a folder with an earlier result is refused, naming
// the folder and --overwrite.
TEST(OutputFolder, EarlierResultIsRefusedWithoutOverwrite) {
  const fs::path dir = FreshDir("refuse");
  WriteEarlierResult(dir);
  const std::string message = testing::InputErrorMessage([&] { PrepareOutputFolder(SynthLike(), dir); });
  EXPECT_NE(message.find(dir.string()), std::string::npos) << message;
  EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
  EXPECT_NE(message.find("3 frames"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir / "frame_000002.png"));
  EXPECT_FALSE(fs::exists(dir / kUnfinishedMarker));
}

// --overwrite removes exactly the earlier result's own files and the temporaries.
TEST(OutputFolder, OverwriteRemovesTheEarlierResultAndTemporariesOnly) {
  const fs::path dir = FreshDir("overwrite");
  WriteEarlierResult(dir);
  Touch(dir / "notes" / "keep.png");
  OutputFolderOptions o = SynthLike();
  o.overwrite = true;
  const OutputFolderSummary s = PrepareOutputFolder(o, dir);
  EXPECT_EQ(s.removed_files, 6);
  EXPECT_EQ(s.removed_temporaries, 1);
  std::vector<std::string> left;
  for (const auto& e : fs::recursive_directory_iterator(dir)) left.push_back(fs::relative(e.path(), dir).string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{".vbc-unfinished", "debug", "notes", "notes/keep.png", "plan.json"}));
}

// Inputs overwritten (issue 26): `vbc synth -o GT` would replace a ground truth; refused even with
// --overwrite.
TEST(OutputFolder, AnotherCommandsResultIsRefusedEvenWithOverwrite) {
  const fs::path dir = FreshDir("truth");
  Touch(dir / "frame_000000.png");
  WriteJsonFile(dir / "summary.json", Json{{"frames", 1}, {"studio_seed", 1}});  // before written_by
  OutputFolderOptions o = SynthLike();
  o.overwrite = true;
  const std::string message = testing::InputErrorMessage([&] { PrepareOutputFolder(o, dir); });
  EXPECT_NE(message.find("vbc studio render"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir / "frame_000000.png"));
  EXPECT_EQ(ResultWrittenBy(dir), "vbc studio render");
}

// `-o GT/backdrop` with the plates read from GT/backdrop, and an output inside the database.
TEST(OutputFolder, OutputThatIsOrIsInsideAnInputIsRefused) {
  const fs::path root = FreshDir("inputs");
  const fs::path plates = root / "gt" / "backdrop";
  Touch(plates / "frame_000000.png");
  OutputFolderOptions o = SynthLike();
  o.overwrite = true;
  o.inputs = {root / "db", plates};
  for (const fs::path& out : {plates, root / "gt" / ".." / "gt" / "backdrop" / "", root / "db" / "out"}) {
    const std::string message = testing::InputErrorMessage([&] { PrepareOutputFolder(o, out); });
    EXPECT_NE(message.find("the input folder"), std::string::npos) << out << ": " << message;
  }
  fs::create_directory_symlink(plates, root / "link");
  EXPECT_NE(testing::InputErrorMessage([&] { PrepareOutputFolder(o, root / "link"); }), "");
  EXPECT_TRUE(fs::exists(plates / "frame_000000.png"));
  EXPECT_FALSE(fs::exists(root / "db"));
  EXPECT_NO_THROW(PrepareOutputFolder(o, root / "gt" / "backdrop2"));
  EXPECT_NO_THROW(PrepareOutputFolder(o, root / "gt"));  // a parent of an input: only its own files
}

// A killed run (the marker left) is replaced by the same command without --overwrite; its stale
// temporaries are removed.
TEST(OutputFolder, UnfinishedResultOfTheSameCommandIsReplaced) {
  const fs::path dir = FreshDir("unfinished");
  PrepareOutputFolder(SynthLike(), dir);
  Touch(dir / "frame_000000.png");
  Touch(dir / ".frame_000001.tmp99-1.png");
  EXPECT_NE(testing::InputErrorMessage([&] { CheckCompleteResult(dir, 1); }).find("unfinished"), std::string::npos);
  const OutputFolderSummary s = PrepareOutputFolder(SynthLike(), dir);
  EXPECT_EQ(s.removed_files, 1);
  EXPECT_EQ(s.removed_temporaries, 1);
  OutputFolderOptions render;
  render.command = "vbc studio render";
  const std::string message = testing::InputErrorMessage([&] { PrepareOutputFolder(render, dir); });
  EXPECT_NE(message.find("unfinished"), std::string::npos) << message;
}

// `vbc eval` scored a folder whose frames came from two runs (issue 26).
TEST(OutputFolder, SummaryWhoseFrameCountDiffersIsAMix) {
  const fs::path dir = FreshDir("mix");
  Touch(dir / "frame_000000.png");
  Touch(dir / "frame_000001.png");
  WriteJsonFile(dir / "summary.json", Json{{"mode", "full"}, {"plan", "p.json"}, {"frames", 1}});
  const std::string message = testing::InputErrorMessage([&] { CheckCompleteResult(dir, 2); });
  EXPECT_NE(message.find("mixed"), std::string::npos) << message;
  EXPECT_NO_THROW(CheckCompleteResult(dir, 1));
}

}  // namespace
}  // namespace vbc
