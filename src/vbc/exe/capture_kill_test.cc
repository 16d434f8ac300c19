// `vbc studio capture` killed with SIGKILL at random moments and rerun gives a database identical
// in content to an uninterrupted run (issue 3 acceptance).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <opencv2/core.hpp>
#include <random>
#include <thread>

#include "vbc/database/catalog.h"
#include "vbc/database/db_info.h"
#include "vbc/exe/kill_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

using testing::SpawnVbc;
using testing::WaitVbc;

void ExpectSameContent(const fs::path& a_dir, const fs::path& b_dir) {
  const Database a = Database::Open(a_dir, true);
  const Database b = Database::Open(b_dir, true);
  ASSERT_EQ(a.TotalFrameCount(), b.TotalFrameCount());
  ASSERT_EQ(a.TotalFrameViewCount(), b.TotalFrameViewCount());
  const auto sa = a.Sequences(), sb = b.Sequences();
  ASSERT_EQ(sa.size(), sb.size());
  for (size_t s = 0; s < sa.size(); ++s) {
    EXPECT_EQ(sa[s].name, sb[s].name);
    EXPECT_EQ(sa[s].complete, sb[s].complete);
    ASSERT_EQ(a.CompletedFrames(sa[s].id), b.CompletedFrames(sb[s].id));
    for (int f : a.CompletedFrames(sa[s].id)) {
      for (PoseKind kind : {PoseKind::kTracked, PoseKind::kTrue}) {
        const auto pa = a.LoadFramePose(sa[s].id, f, kind), pb = b.LoadFramePose(sb[s].id, f, kind);
        ASSERT_EQ(pa.has_value(), pb.has_value());
        if (pa) EXPECT_EQ(pa->joints_in_world, pb->joints_in_world);
      }
      for (int c = 0; c < a.NumCameras(); ++c) {
        const FrameViewRecord va = a.LoadFrameView(sa[s].id, f, c), vb = b.LoadFrameView(sb[s].id, f, c);
        EXPECT_EQ(va.visible_facets.words, vb.visible_facets.words);
        ASSERT_TRUE(va.registered && vb.registered);
        EXPECT_EQ(va.registered->joints, vb.registered->joints);
        EXPECT_EQ(cv::norm(a.ReadImage(sa[s].id, f, c), b.ReadImage(sb[s].id, f, c), cv::NORM_INF), 0.0)
            << sa[s].name << " frame " << f << " camera " << c;
        EXPECT_EQ(cv::norm(a.ReadMask(sa[s].id, f, c), b.ReadMask(sb[s].id, f, c), cv::NORM_INF), 0.0);
      }
    }
  }
}

TEST(CaptureKill, KilledAndResumedEqualsUninterrupted) {
  if (!fs::exists("/usr/share/assimp/models/Collada/human.zae")) GTEST_SKIP() << "human.zae absent";
  const fs::path dir = testing::TempDir("capture_kill");
  fs::remove_all(dir);
  fs::create_directories(dir);
  ASSERT_EQ(WaitVbc(SpawnVbc({"actor", "build", "--sample", "-o", (dir / "sample.glb").string()})), 0);
  testing::WriteThreeCameraRig(dir / "rig.json");
  auto capture_args = [&](const fs::path& out) {
    return std::vector<std::string>{"studio", "capture", "--actor", (dir / "sample.glb").string(), "--rig",
                                    (dir / "rig.json").string(), "--motion", "builtin:walk", "--motion",
                                    "builtin:punch", "--directions", "2", "--frames", "12", "--fps", "30",
                                    "-o", out.string()};
  };
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(WaitVbc(SpawnVbc(capture_args(dir / "reference"))), 0);
  const double full_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  // Kill at random moments within a full run's duration, then let a resumed run finish.
  const int kills = testing::KillAtRandomMoments(capture_args(dir / "killed"), full_ms, 20261213, 0.1, 0.4, 6, 40);
  ASSERT_EQ(WaitVbc(SpawnVbc(capture_args(dir / "killed"))), 0);
  EXPECT_GE(kills, 3) << "the capture finished before it could be killed often enough";
  const VerifyReport report = VerifyDatabase(dir / "killed");
  EXPECT_TRUE(report.ok()) << report.ToText();
  ExpectSameContent(dir / "reference", dir / "killed");
}

}  // namespace
}  // namespace vbc
