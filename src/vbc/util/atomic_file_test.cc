#include "vbc/util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/full_disk_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

TEST(AtomicFile, WritesAndReadsBack) {
  const fs::path path = testing::TempDir("atomic") / "sub" / "a.txt";
  fs::remove(path);
  WriteBytesAtomically(path, "hello\n");
  EXPECT_EQ(ReadFileToString(path), "hello\n");
}

TEST(AtomicFile, FailedWriteLeavesOldFileAndNoTemporary) {
  const fs::path dir = testing::TempDir("atomic_fail");
  const fs::path path = dir / "keep.txt";
  WriteBytesAtomically(path, "old");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const fs::path& tmp) {
                                     std::ofstream(tmp) << "partial";
                                     throw InputError("interrupted");
                                   }),
               InputError);
  EXPECT_EQ(ReadFileToString(path), "old");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    (void)entry;
    ++files;
  }
  EXPECT_EQ(files, 1) << "temporary file left behind";
}

TEST(AtomicFile, CreateFolderMakesParentsAndNamesAFileInTheWay) {
  const fs::path dir = testing::TempDir("create_folder");
  fs::remove_all(dir);
  CreateFolder(dir / "a" / "b");
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  CreateFolder(dir / "a" / "b");  // existing: nothing to do
  WriteBytesAtomically(dir / "file", "x");
  for (const fs::path& bad : {dir / "file", dir / "file" / "sub"}) {
    const std::string message = testing::InputErrorMessage([&] { CreateFolder(bad); });
    EXPECT_NE(message.find(bad.string()), std::string::npos) << message;
    EXPECT_NE(message.find("cannot create folder"), std::string::npos) << message;
  }
  EXPECT_EQ(ReadFileToString(dir / "file"), "x");
}

// A full disk names the file and the problem (issue 26), and leaves no temporary file.
TEST(AtomicFile, FullDiskIsNoSpaceLeftWritingTheFile) {
  const fs::path dir = testing::TempDir("atomic_full_disk") / "mnt";
  const std::optional<std::string> message = testing::MessageOnFullDisk(dir, [](const fs::path& folder) {
    WriteBytesAtomically(folder / "frame_000000.png", std::string(256 * 1024, 'p'));
  });
  if (!message) GTEST_SKIP() << "cannot mount a tmpfs in a user namespace here";
  EXPECT_EQ(*message, "no space left on device writing " + (dir / "frame_000000.png").string());
  const std::optional<std::string> probe = testing::MessageOnFullDisk(dir, [](const fs::path& folder) {
    CheckCanWriteBeside(folder / "video.mp4");
  });
  ASSERT_TRUE(probe);
  EXPECT_EQ(*probe, "no space left on device writing " + (dir / "video.mp4").string());
}

}  // namespace
}  // namespace vbc
