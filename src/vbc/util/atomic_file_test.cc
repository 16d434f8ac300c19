#include "vbc/util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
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

}  // namespace
}  // namespace vbc
