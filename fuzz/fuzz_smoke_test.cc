// The fuzz smoke test of the default build (and so of CI): every harness entry (fuzz_entries.h)
// fed VBC_FUZZ_SMOKE_RUNS mutants (default 5000) of its seed corpus (fuzz/seeds/<harness>/, the
// kept findings in fuzz/regressions/<harness>/, Debian's assimp-testmodels BVH and .glb files,
// and the shared data's Qualisys calibration when present), made by fuzz/mutator.h from the
// seed VBC_FUZZ_SMOKE_SEED (default 1, so a failure repeats). Each mutant must be read or refused
// with an InputError. A mutant that lets anything else escape is written to
// TMPDIR/vbc_test_fuzz_smoke/<harness>-<n>.finding and fails the test; the input running when a
// crash ends the process is <harness>.last there. This is not libFuzzer: no coverage guidance,
// no sanitizers (scripts/fuzz does that, clang-built).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "fuzz/fuzz_common.h"
#include "fuzz/fuzz_entries.h"
#include "fuzz/mutator.h"
#include "vbc/util/test_paths.h"

namespace vbc::fuzz {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The files of `folder` (none when it is absent) with `extension` ("" = any) and at most
// `max_bytes`, in name order so that the mutants do not depend on the directory's order.
std::vector<std::string> CorpusFiles(const fs::path& folder, const std::string& extension, uintmax_t max_bytes) {
  std::vector<fs::path> paths;
  if (fs::is_directory(folder)) {
    for (const fs::directory_entry& e : fs::directory_iterator(folder)) {
      if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
      if (!extension.empty() && e.path().extension() != extension) continue;
      if (e.file_size() <= max_bytes) paths.push_back(e.path());
    }
  }
  std::sort(paths.begin(), paths.end());
  std::vector<std::string> files;
  for (const fs::path& p : paths) files.push_back(ReadBytes(p));
  return files;
}

// What scripts/fuzz starts each harness from, and the largest input it generates.
std::vector<std::string> Corpus(const std::string& harness) {
  const fs::path root = VBC_FUZZ_DIR;
  std::vector<std::string> corpus = CorpusFiles(root / "seeds" / harness, "", 1 << 20);
  for (std::string& f : CorpusFiles(root / "regressions" / harness, "", 1 << 20)) corpus.push_back(std::move(f));
  const fs::path models = testing::AssimpModelsDir();
  const fs::path demo = testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson/calibration";
  if (harness == "cameras_qualisys") {
    for (std::string& f : CorpusFiles(demo, ".txt", 1 << 20)) corpus.push_back(std::move(f));
  } else if (harness == "bvh") {
    for (std::string& f : CorpusFiles(models / "BVH", ".bvh", 64 << 10)) corpus.push_back(std::move(f));
  } else if (harness == "actor_glb" && fs::is_directory(models)) {
    std::vector<fs::path> folders;
    for (const fs::directory_entry& e : fs::recursive_directory_iterator(models)) {
      if (e.is_regular_file() && e.path().extension() == ".glb") folders.push_back(e.path().parent_path());
    }
    std::sort(folders.begin(), folders.end());
    folders.erase(std::unique(folders.begin(), folders.end()), folders.end());
    for (const fs::path& folder : folders) {
      for (std::string& f : CorpusFiles(folder, ".glb", 256 << 10)) corpus.push_back(std::move(f));
    }
  }
  return corpus;
}

size_t MaxSize(const std::string& harness) {
  static const std::map<std::string, size_t> sizes = {
      {"bvh", 65536}, {"actor_glb", 262144}, {"cameras_easymocap", 16384}, {"cameras_qualisys", 16384}};
  const auto it = sizes.find(harness);
  return it != sizes.end() ? it->second : 8192;
}

int EnvInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::atoi(v) : fallback;
}

class FuzzSmoke : public ::testing::Test {
 protected:
  void TearDown() override { fs::remove_all(ScratchFolder()); }
};

TEST_F(FuzzSmoke, EveryHarnessReadsOrRefusesMutantsOfItsCorpusByName) {
  const int runs = EnvInt("VBC_FUZZ_SMOKE_RUNS", 5000);
  const int seed = EnvInt("VBC_FUZZ_SMOKE_SEED", 1);
  const fs::path out = testing::TempDir("fuzz_smoke");
  fs::remove_all(out);
  fs::create_directories(out);
  int harness_index = 0;
  for (const NamedEntry& e : Entries()) {
    const std::string name = e.name;
    SCOPED_TRACE(name);
    std::vector<std::string> corpus = Corpus(name);
    if (corpus.empty()) corpus.push_back("");  // e.g. actor_glb without assimp-testmodels
    std::cout << name << ": " << runs << " mutants of " << corpus.size() << " corpus file(s)" << std::endl;
    Mutator mutator(std::move(corpus), static_cast<uint64_t>(seed) * 1000 + harness_index++, MaxSize(name));
    const fs::path last = out / (name + ".last");
    for (int n = 0; n < runs; ++n) {
      const std::string input = mutator.Next();
      std::ofstream(last, std::ios::binary | std::ios::trunc) << input;
      std::string escaped;
      try {
        e.entry(reinterpret_cast<const uint8_t*>(input.data()), input.size());
      } catch (const std::exception& error) {
        escaped = error.what();
      } catch (...) {
        escaped = "an exception that is not a std::exception";
      }
      if (!escaped.empty()) {
        const fs::path finding = out / (name + "-" + std::to_string(n) + ".finding");
        std::ofstream(finding, std::ios::binary) << input;
        ADD_FAILURE() << "mutant " << n << " (seed " << seed << ") let this escape: " << escaped << "\n  input: " << finding;
        break;  // the next harness
      }
    }
    fs::remove(last);
  }
}

TEST(Mutator, IsDeterministicAndStaysWithinItsSize) {
  const std::vector<std::string> corpus = {"{\"fps\": 30, \"frames\": \"0:10\"}", "HIERARCHY\nROOT Hips\n"};
  Mutator a(corpus, 7, 40), b(corpus, 7, 40), c(corpus, 8, 40);
  int differ_from_corpus = 0, differ_between_seeds = 0;
  for (int i = 0; i < 500; ++i) {
    const std::string x = a.Next(), y = b.Next(), z = c.Next();
    EXPECT_EQ(x, y) << i;
    EXPECT_LE(x.size(), 40u);
    differ_from_corpus += x != corpus[0] && x != corpus[1];
    differ_between_seeds += x != z;
  }
  EXPECT_GT(differ_from_corpus, 450);
  EXPECT_GT(differ_between_seeds, 450);
  EXPECT_THROW(Mutator({}, 1, 10), std::invalid_argument);
}

}  // namespace
}  // namespace vbc::fuzz
