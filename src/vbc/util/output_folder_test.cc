#include "vbc/util/output_folder.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <map>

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
  // The earlier result is kept aside until the new one is finished.
  EXPECT_EQ(left, (std::vector<std::string>{".vbc-previous", ".vbc-previous/.moved", ".vbc-previous/debug",
                                            ".vbc-previous/debug/sources_000000.png",
                                            ".vbc-previous/frame_000000.png", ".vbc-previous/frame_000001.png",
                                            ".vbc-previous/frame_000002.png", ".vbc-previous/summary.json",
                                            ".vbc-previous/video.mp4", ".vbc-unfinished", "debug", "notes",
                                            "notes/keep.png", "plan.json"}));
  FinishOutputFolder(dir);
  EXPECT_FALSE(fs::exists(dir / ".vbc-previous"));
}

// The files of a result folder with their contents (the hidden ones too), for comparisons.
std::map<std::string, std::string> Contents(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file())
      files[fs::relative(e.path(), dir).string()] =
          std::string(std::istreambuf_iterator<char>(std::ifstream(e.path()).rdbuf()), {});
  return files;
}

// --overwrite killed at any moment (issue 26 item 3) leaves the old result or the new one: the old
// one is moved aside, not removed, until the new one is finished, and the next run restores it
// when the new one is unfinished (before, a kill left a folder with neither).
TEST(OutputFolder, OverwriteKilledAtAnyMomentKeepsTheOldResultOrTheNew) {
  OutputFolderOptions overwrite = SynthLike();
  overwrite.overwrite = true;
  const fs::path dir = FreshDir("overwrite_killed");
  WriteEarlierResult(dir);
  fs::remove(dir / ".frame_000005.tmp28308-10.png");
  const std::map<std::string, std::string> old_result = Contents(dir);
  auto expect_old_result_after_next_run = [&](const std::string& when) {
    // The next run, even one refused (no --overwrite), first puts the old result back.
    EXPECT_NE(testing::InputErrorMessage([&] { PrepareOutputFolder(SynthLike(), dir); }).find("--overwrite"),
              std::string::npos)
        << when;
    EXPECT_EQ(Contents(dir), old_result) << when;
    EXPECT_NO_THROW(CheckCompleteResult(dir, 3)) << when;
  };

  // Killed while writing the new result: 1 of its frames written, the old one aside.
  PrepareOutputFolder(overwrite, dir);
  Touch(dir / "frame_000000.png", "new");
  Touch(dir / ".frame_000001.tmp99-1.png", "half");
  expect_old_result_after_next_run("killed while writing the new result");

  // Killed while moving the old result aside: marked unfinished, two of its files moved.
  WriteBytesAtomically(dir / kUnfinishedMarker, "vbc synth\n");
  fs::create_directories(dir / ".vbc-previous");
  fs::rename(dir / "summary.json", dir / ".vbc-previous" / "summary.json");
  fs::rename(dir / "video.mp4", dir / ".vbc-previous" / "video.mp4");
  expect_old_result_after_next_run("killed while moving the old result aside");

  // Finished: the new result alone; killed before the old one was removed: removed by the next run.
  PrepareOutputFolder(overwrite, dir);
  for (int i = 0; i < 2; ++i) Touch(dir / fmt::format("frame_{:06d}.png", i), "new");
  WriteJsonFile(dir / "summary.json", Json{{"written_by", "vbc synth"}, {"frames", 2}});
  fs::remove(dir / kUnfinishedMarker);  // FinishOutputFolder killed after its first step
  const std::map<std::string, std::string> new_result = [&] {
    std::map<std::string, std::string> c = Contents(dir);
    for (auto it = c.begin(); it != c.end();) it = it->first.rfind(".vbc-previous", 0) == 0 ? c.erase(it) : ++it;
    return c;
  }();
  EXPECT_NO_THROW(CheckCompleteResult(dir, 2));
  EXPECT_NE(testing::InputErrorMessage([&] { PrepareOutputFolder(SynthLike(), dir); }).find("--overwrite"),
            std::string::npos);
  EXPECT_EQ(Contents(dir), new_result);
  EXPECT_FALSE(fs::exists(dir / ".vbc-previous"));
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
