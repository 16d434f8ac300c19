// `vbc slurm`: the scripts --dry-run writes (a job array of N tasks with --shard, a merge or
// assembly job), and `vbc slurm status`. The cluster run itself is tests/slurm/cluster_test.sh
// (label slurm).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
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

// What `vbc COMMAND` prints (a shell command line after the binary).
std::string Output(const std::string& command) {
  FILE* pipe = ::popen((std::string(VBC_EXE) + " " + command + " 2>/dev/null").c_str(), "r");
  std::string out;
  char buffer[256];
  while (pipe != nullptr && std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
  if (pipe != nullptr) EXPECT_EQ(::pclose(pipe), 0) << command;
  return out;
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

  // Segmentation: the database first, as in vbc db segment DB ...; its merge; its status from the
  // (empty) staging area: every shard not started, the merge waiting.
  const fs::path seg = dir / "seg";
  ASSERT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "segment", seg.string(), "--prior", "off", "--tasks", "3",
                                                "--partition", "big", "--dry-run"})),
            0);
  const std::string seg_array = Read(seg / "slurm" / "segment-array.sbatch");
  EXPECT_NE(seg_array.find("#SBATCH --array=0-2\n"), std::string::npos) << seg_array;
  EXPECT_NE(seg_array.find("#SBATCH --partition=big\n"), std::string::npos) << seg_array;
  EXPECT_NE(seg_array.find("'db' 'segment' '" + seg.string() + "' '--prior' 'off' '--shard' \"${SLURM_ARRAY_TASK_ID}/3\""),
            std::string::npos)
      << seg_array;
  const std::string seg_merge = Read(seg / "slurm" / "segment-merge.sbatch");
  EXPECT_NE(seg_merge.find("'db' 'merge' '" + fs::absolute(seg).string() + "'"), std::string::npos) << seg_merge;
  const Json status = Json::parse(Output("slurm status '" + seg.string() + "' --json"));
  EXPECT_EQ(status["kind"], "segment");
  EXPECT_EQ(status["shards"], Json({"not started", "not started", "not started"}));
  EXPECT_EQ(status["final"], "waiting");
  // The catalog a segmentation runs on was there before it was submitted: merged only once the
  // merge has written it, after the submission.
  const fs::path catalog = seg / "catalog.sqlite";
  { std::ofstream(catalog) << "written by the capture"; }
  const auto submitted = fs::last_write_time(seg / "slurm" / "jobs.json");
  fs::last_write_time(catalog, submitted - std::chrono::seconds(10));
  EXPECT_EQ(Json::parse(Output("slurm status '" + seg.string() + "' --json"))["final"], "waiting");
  fs::last_write_time(catalog, submitted + std::chrono::seconds(10));
  EXPECT_EQ(Json::parse(Output("slurm status '" + seg.string() + "' --json"))["final"], "merged");
  fs::remove(catalog);
  // Without the database first it is refused.
  EXPECT_EQ(testing::WaitVbc(testing::SpawnVbc({"slurm", "segment", "--prior", "off", "--tasks", "2", "--dry-run"})), 2);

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
