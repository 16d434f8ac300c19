// `vbc synth` killed with SIGKILL at random moments and rerun (without --overwrite: the killed
// run's folder is marked unfinished) gives frames and a video identical to an uninterrupted run,
// and a folder with no stray files (issue 26 acceptance).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <thread>

#include "vbc/exe/kill_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

const fs::path kSampleMesh = "/usr/share/assimp/models/Collada/human.zae";
const fs::path kBoxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";

using testing::SpawnVbc;
using testing::WaitVbc;

std::vector<std::string> Listing(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    names.push_back(fs::relative(entry.path(), dir).string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<cv::Mat> DecodeVideo(const fs::path& file) {
  cv::VideoCapture capture(file.string(), cv::CAP_FFMPEG);
  std::vector<cv::Mat> frames;
  for (cv::Mat frame; capture.read(frame);) frames.push_back(frame.clone());
  return frames;
}

TEST(SynthKill, KilledAndRerunEqualsUninterrupted) {
  if (!fs::exists(kSampleMesh) || !fs::exists(kBoxing)) GTEST_SKIP() << "assimp-testmodels absent";
  const fs::path dir = testing::TempDir("synth_kill");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string actor = (dir / "sample.glb").string();
  ASSERT_EQ(WaitVbc(SpawnVbc({"actor", "build", "--sample", "-o", actor})), 0);
  testing::WriteThreeCameraRig(dir / "rig.json");
  ASSERT_EQ(WaitVbc(SpawnVbc({"studio", "capture", "--actor", actor, "--rig", (dir / "rig.json").string(), "--motion",
                        "builtin:walk", "--motion", "builtin:punch", "--frames", "15", "--fps", "30", "-o",
                        (dir / "db").string()})),
            0);
  ASSERT_EQ(WaitVbc(SpawnVbc({"query", "create", "--actor", actor, "--motion", kBoxing.string(), "--frames", "0:24",
                        "--size", "160x120", "-o", (dir / "query.json").string()})),
            0);
  ASSERT_EQ(WaitVbc(SpawnVbc({"retrieve", "--db", (dir / "db").string(), "--query", (dir / "query.json").string(), "-o",
                        (dir / "plan.json").string()})),
            0);
  auto synth_args = [&](const fs::path& out) {
    return std::vector<std::string>{"--threads", "2", "synth", "--plan", (dir / "plan.json").string(), "-o",
                                    out.string()};
  };
  // The first run fits the lighting (cached beside the plan); time the second, cached one.
  ASSERT_EQ(WaitVbc(SpawnVbc(synth_args(dir / "warmup"))), 0);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(WaitVbc(SpawnVbc(synth_args(dir / "reference"))), 0);
  const double full_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  // Kill at random moments within a full run's duration, then let a rerun finish.
  const int kills = testing::KillAtRandomMoments(synth_args(dir / "killed"), full_ms, 20261224, 0.2, 0.95, 4, 30);
  EXPECT_GE(kills, 3) << "synth finished before it could be killed often enough";
  ASSERT_EQ(WaitVbc(SpawnVbc(synth_args(dir / "killed"))), 0);

  EXPECT_EQ(Listing(dir / "killed"), Listing(dir / "reference"));
  for (int t = 0; t < 24; ++t) {
    const std::string name = fmt::format("frame_{:06d}.png", t);
    const cv::Mat a = cv::imread((dir / "reference" / name).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat b = cv::imread((dir / "killed" / name).string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(a.empty() || b.empty()) << name;
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << name;
  }
  const std::vector<cv::Mat> va = DecodeVideo(dir / "reference" / "video.mp4");
  const std::vector<cv::Mat> vb = DecodeVideo(dir / "killed" / "video.mp4");
  ASSERT_EQ(va.size(), 24u);
  ASSERT_EQ(vb.size(), va.size());
  for (size_t t = 0; t < va.size(); ++t) EXPECT_EQ(cv::norm(va[t], vb[t], cv::NORM_INF), 0) << "video frame " << t;
}

}  // namespace
}  // namespace vbc
