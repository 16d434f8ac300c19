// Every input kept in fuzz/regressions/<harness>/ (the findings of scripts/fuzz, each fixed) goes
// through its harness's entry in the default build: it must be read or refused with an
// InputError, nothing else.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "fuzz/fuzz_entries.h"

namespace vbc::fuzz {
namespace {

namespace fs = std::filesystem;

TEST(FuzzRegressions, EveryKeptInputIsReadOrRefusedByName) {
  const fs::path root = VBC_FUZZ_REGRESSIONS_DIR;
  ASSERT_TRUE(fs::is_directory(root)) << root;
  int inputs = 0;
  for (const NamedEntry& e : Entries()) {
    const fs::path folder = root / e.name;
    if (!fs::is_directory(folder)) continue;
    for (const fs::directory_entry& file : fs::directory_iterator(folder)) {
      if (!file.is_regular_file() || file.path().filename() == "README.md") continue;
      std::ifstream in(file.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      SCOPED_TRACE(file.path().string());
      EXPECT_NO_THROW(e.entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
      ++inputs;
    }
  }
  EXPECT_GT(inputs, 0) << "no inputs under " << root;
}

// The entries accept the empty input and refuse garbage by name (a smoke test of the harnesses
// themselves: a harness that threw on everything would hide findings).
TEST(FuzzRegressions, EveryEntryTakesEmptyAndGarbageInput) {
  const std::string garbage = "\x01\xff{[\"<?xml HIERARCHY ROOT";
  for (const NamedEntry& e : Entries()) {
    SCOPED_TRACE(e.name);
    EXPECT_NO_THROW(e.entry(nullptr, 0));
    EXPECT_NO_THROW(e.entry(reinterpret_cast<const uint8_t*>(garbage.data()), garbage.size()));
  }
}

}  // namespace
}  // namespace vbc::fuzz
