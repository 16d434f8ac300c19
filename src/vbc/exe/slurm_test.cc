// `vbc slurm`: the scripts --dry-run writes (a job array of N tasks with --shard, a merge or
// assembly job), and `vbc slurm status`. The cluster run itself is tests/slurm/cluster_test.sh
// (label slurm).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "vbc/exe/kill_test_util.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Slurm, DryRunWritesAnArrayAndAJobThatDependsOnIt) {
  const fs::path dir = testing::TempDir("slurm_dry_run");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path db = dir / "db";
  ASSERT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "capture", "--tasks", "4", "--mem", "3G", "--time", "0:30:00",
                                                "--dry-run", "--actor", "actor.glb", "--motion", "builtin:walk", "-o",
                                                db.string()})),
            0);
  const std::string array = Read(db / "slurm" / "capture-array.sbatch");
  EXPECT_NE(array.find("#SBATCH --array=0-3\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --mem=3G\n"), std::string::npos) << array;
  EXPECT_NE(array.find("#SBATCH --time=0:30:00\n"), std::string::npos) << array;
  EXPECT_NE(array.find("'studio' 'capture' '--actor' 'actor.glb'"), std::string::npos) << array;
  EXPECT_NE(array.find("'--shard' \"${SLURM_ARRAY_TASK_ID}/4\""), std::string::npos) << array;
  const std::string merge = Read(db / "slurm" / "capture-merge.sbatch");
  EXPECT_NE(merge.find("'db' 'merge' '" + fs::absolute(db).string() + "'"), std::string::npos) << merge;
  const Json jobs = ReadJsonFile(db / "slurm" / "jobs.json");
  EXPECT_EQ(jobs["tasks"], 4);
  EXPECT_EQ(jobs["array_job"], "");

  // Synthesis: the assembly job; status from the (empty) staging area.
  const fs::path out = dir / "out";
  ASSERT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "synth", "--tasks", "2", "--dry-run", "--plan", "plan.json",
                                                "--no-video", "-o", out.string()})),
            0);
  EXPECT_NE(Read(out / "slurm" / "synth-assemble.sbatch").find("'synth' '--assemble' '-o'"), std::string::npos);
  EXPECT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "status", out.string()})), 0);
  // A command without its target, or with --shard, is refused.
  EXPECT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "track", "--tasks", "2", "--dry-run"})), 2);
  EXPECT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "synth", "--tasks", "2", "--dry-run", "--shard", "0/2", "-o",
                                                out.string()})),
            2);
}

}  // namespace
}  // namespace vbc
