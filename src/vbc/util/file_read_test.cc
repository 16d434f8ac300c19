#include "vbc/util/file_read.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>

#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

using ::testing::HasSubstr;

TEST(FileRead, ReadsARegularFile) {
  const fs::path path = testing::TempDir("file_read") / "a.txt";
  WriteBytesAtomically(path, "hello\n");
  EXPECT_EQ(ReadFileToString(path), "hello\n");
}

TEST(FileRead, MissingFileErrorNamesIt) {
  const std::string message =
      testing::InputErrorMessage([] { ReadFileToString("/nonexistent/vbc/file.txt"); });
  EXPECT_THAT(message, HasSubstr("/nonexistent/vbc/file.txt"));
  EXPECT_THAT(message, HasSubstr("no such file"));
}

// A link to /dev/zero was read without end (issue 26); a FIFO would block.
TEST(FileRead, RefusesDevicesFifosAndFolders) {
  const fs::path dir = testing::TempDir("file_read_special");
  const fs::path link = dir / "zero.bvh";
  fs::remove(link);
  fs::create_symlink("/dev/zero", link);
  const fs::path fifo = dir / "fifo.json";
  fs::remove(fifo);
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  for (const fs::path& path : {link, fifo}) {
    const std::string message = testing::InputErrorMessage([&] { ReadFileToString(path); });
    EXPECT_THAT(message, HasSubstr(path.string()));
    EXPECT_THAT(message, HasSubstr("not a regular file"));
    EXPECT_NE(testing::InputErrorMessage([&] { CheckInputFile(path); }), "");
  }
  EXPECT_THAT(testing::InputErrorMessage([&] { ReadFileToString(dir); }), HasSubstr("is a folder"));
}

TEST(FileRead, RefusesFilesOverTheLimit) {
  const fs::path path = testing::TempDir("file_read") / "big.txt";
  WriteBytesAtomically(path, std::string(100, 'x'));
  EXPECT_EQ(ReadFileToString(path, 100).size(), 100u);
  const std::string message = testing::InputErrorMessage([&] { ReadFileToString(path, 99); });
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("is 100 bytes, more than the 99 bytes"));
}

}  // namespace
}  // namespace vbc
