#include "vbc/motion/resample.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "vbc/geometry/rotation.h"
#include "vbc/motion/motion_import.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

double MaxRotationDifference(const Pose& a, const Pose& b) {
  double worst = 0;
  for (size_t j = 0; j < a.rotations.size(); ++j) {
    worst = std::max(worst, RotationAngle(a.rotations[j].inverse() * b.rotations[j]));
  }
  return worst;
}

Motion Clip0101() { return ImportMotion({}, testing::AssimpModelsDir() / "BVH/01_01.bvh"); }

TEST(Resample, HalfFpsHalvesFramesAndKeepsCoincidentFrames) {
  VBC_REQUIRE_FILE(testing::AssimpModelsDir() / "BVH/01_01.bvh");
  const Motion m = Clip0101();
  const Motion half = ResampleMotion(m, 60.0);
  EXPECT_EQ(half.num_frames(), m.num_frames() / 2);  // 2752 -> 1376
  EXPECT_DOUBLE_EQ(half.fps, 60.0);
  EXPECT_NEAR(half.duration_s(), m.duration_s(), 1.0 / 60);
  for (int i = 0; i < half.num_frames(); i += 97) {
    EXPECT_LT(MaxRotationDifference(half.frames[i], m.frames[2 * i]), 1e-9) << i;
    EXPECT_LT((half.frames[i].root_translation - m.frames[2 * i].root_translation).norm(), 1e-9);
  }
}

TEST(Resample, DoubleFpsInterpolatesBetweenFrames) {
  VBC_REQUIRE_FILE(testing::AssimpModelsDir() / "BVH/01_01.bvh");
  const Motion m = Clip0101();
  const Motion twice = ResampleMotion(m, 240.0);
  EXPECT_EQ(twice.num_frames(), 2 * m.num_frames() - 1);
  for (int i = 0; i + 1 < m.num_frames(); i += 131) {
    EXPECT_LT(MaxRotationDifference(twice.frames[2 * i], m.frames[i]), 1e-9);
    // The midpoint is half-way: equally far (in angle) from both neighbours.
    const Pose& mid = twice.frames[2 * i + 1];
    for (size_t j = 0; j < mid.rotations.size(); ++j) {
      const double da = RotationAngle(m.frames[i].rotations[j].inverse() * mid.rotations[j]);
      const double db = RotationAngle(m.frames[i + 1].rotations[j].inverse() * mid.rotations[j]);
      EXPECT_NEAR(da, db, 1e-9);
    }
    EXPECT_LT((mid.root_translation -
               0.5 * (m.frames[i].root_translation + m.frames[i + 1].root_translation)).norm(), 1e-9);
  }
  EXPECT_THROW(ResampleMotion(m, 0.0), InputError);
}

TEST(Resample, FrameRanges) {
  FrameRange r = ParseFrameRange("10:20:2");
  EXPECT_EQ(r.begin, 10);
  EXPECT_EQ(r.end, 20);
  EXPECT_EQ(r.step, 2);
  r = ParseFrameRange("::3");
  EXPECT_EQ(r.begin, 0);
  EXPECT_EQ(r.end, -1);
  EXPECT_EQ(r.step, 3);
  r = ParseFrameRange("7");
  EXPECT_EQ(r.begin, 7);
  EXPECT_EQ(r.end, 8);
  for (const char* bad : {"a:b", "5:5", "1:2:0", "-1:", "1:2:3:4", ""}) {
    EXPECT_THROW(ParseFrameRange(bad), InputError) << bad;
  }
  try {
    ParseFrameRange("x:3", "--frames");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--frames"), std::string::npos);
  }

  Motion m;
  m.skeleton.joint_names = {"a"};
  m.skeleton.parents = {-1};
  m.skeleton.rest_offsets = {Vec3d::Zero()};
  m.skeleton.rest_rotations = {Quatd::Identity()};
  m.fps = 120;
  for (int f = 0; f < 10; ++f) {
    Pose p = RestPose(m.skeleton);
    p.root_translation.x() = f;
    m.frames.push_back(p);
  }
  const Motion s = SelectFrames(m, ParseFrameRange("1:8:3"));
  ASSERT_EQ(s.num_frames(), 3);  // 1, 4, 7
  EXPECT_EQ(s.frames[2].root_translation.x(), 7);
  EXPECT_DOUBLE_EQ(s.fps, 40);
  EXPECT_THROW(SelectFrames(m, ParseFrameRange("5:20")), InputError);
}

// "0:99999999999999999999" wrapped to -1, "the clip's end", and meant all frames (issue 26).
TEST(Resample, FrameNumbersBeyondTheLimitAreRefused) {
  for (const char* huge : {"0:99999999999999999999", "99999999999999999999:", "0:10:99999999999"}) {
    const std::string message = testing::InputErrorMessage([&] { ParseFrameRange(huge, "q.json: motion.frames"); });
    EXPECT_NE(message.find("q.json: motion.frames"), std::string::npos) << message;
    EXPECT_NE(message.find(fmt::format("is outside the allowed [0, {}]", kMaxMotionFrames)), std::string::npos)
        << message;
  }
}

// A query at fps 1e308 ended in "internal error: vector::_M_default_append"; at 1e6 retrieval grew
// without bound (issue 26).
TEST(Resample, TargetRatesAndFrameCountsBeyondTheLimitsAreRefused) {
  Motion m;
  m.source = "clip.bvh";
  m.skeleton.joint_names = {"a"};
  m.skeleton.parents = {-1};
  m.skeleton.rest_offsets = {Vec3d::Zero()};
  m.skeleton.rest_rotations = {Quatd::Identity()};
  m.fps = kMinFrameRate;
  m.frames.assign(20, RestPose(m.skeleton));
  for (double fps : {1e308, 1e6, 0.0}) {
    const std::string message = testing::InputErrorMessage([&] { ResampleMotion(m, fps); });
    EXPECT_NE(message.find("clip.bvh: resampling target: frame rate"), std::string::npos) << message;
  }
  // 19 s at 0.01 fps (1900 s) at 1000 fps: 1.9 million frames.
  const std::string message = testing::InputErrorMessage([&] { ResampleMotion(m, kMaxFrameRate); });
  EXPECT_NE(message.find(fmt::format("clip.bvh: resampling: 20 frames at 0.01 fps give 1.9e+06 frames at 1000 fps, "
                                     "more than the allowed {}", kMaxMotionFrames)),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace vbc
