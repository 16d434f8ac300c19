#include "vbc/motion/basic_motions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "vbc/body/joint_names.h"
#include "vbc/motion/bvh_export.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/motion_test_util.h"
#include "vbc/motion/retarget.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::SyntheticCmuActor;

constexpr double kUnit = 0.0564;  // metres per CMU unit

Vec3d At(const Motion& m, int frame, const std::string& joint) {
  const int j = m.skeleton.FindJoint(joint);
  EXPECT_GE(j, 0) << joint;
  return JointPositionsAtFrame(m, frame)[j];
}

// Natural cycle length of a motion, read from its note.
double CycleSeconds(const Motion& m) {
  const std::string& note = m.notes.front();
  const size_t at = note.find("cycle ");
  EXPECT_NE(at, std::string::npos) << note;
  return std::stod(note.substr(at + 6));
}

TEST(BasicMotions, EveryNameBuildsOnTheCmuSkeleton) {
  const std::vector<std::string> names = BasicMotionNames();
  ASSERT_EQ(names.size(), 11u);
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(IsBasicMotionName(name));
    const Motion m = MakeBasicMotion(name, {});
    EXPECT_EQ(m.source, "builtin:" + name);
    EXPECT_EQ(m.format, "builtin");
    EXPECT_DOUBLE_EQ(m.fps, 45.0);
    EXPECT_DOUBLE_EQ(m.unit_hint_m, kUnit);
    EXPECT_EQ(m.skeleton.num_joints(), 31);
    EXPECT_EQ(DetectJointConvention(m.skeleton.joint_names).value_or(""), "cmu_mb");
    for (const std::string& joint : m.skeleton.joint_names) {
      EXPECT_NE(std::find(HubJointNames().begin(), HubJointNames().end(), joint), HubJointNames().end()) << joint;
    }
    // Natural lengths: one or more cycles, between 1.3 s and 4 s.
    EXPECT_GE(m.duration_s(), 1.3);
    EXPECT_LE(m.duration_s(), 4.0);
    EXPECT_GE(m.duration_s() + 1e-9, CycleSeconds(m) - 1.0 / m.fps);
    // Upright and about 30 units tall in the rest pose; head above the hips in every frame.
    const auto rest = JointPositions(RestWorldFromJoint(m.skeleton));
    EXPECT_NEAR(rest[m.skeleton.FindJoint("Head")].y() * kUnit, 1.54, 0.02);
    for (int f = 0; f < m.num_frames(); f += 5) {
      EXPECT_GT(At(m, f, "Head").y(), At(m, f, "Hips").y() + 0.3 / kUnit) << "frame " << f;
    }
    // The limbs reached their IK targets.
    for (const std::string& note : m.notes) EXPECT_EQ(note.find("out of reach"), std::string::npos) << note;
  }
}

TEST(BasicMotions, RequestedFpsAndDuration) {
  BasicMotionOptions o;
  o.fps = 30;
  o.duration_s = 2.5;
  for (const std::string& name : {"walk", "jump", "wave"}) {
    const Motion m = MakeBasicMotion(name, o);
    EXPECT_EQ(m.num_frames(), 76) << name;
    EXPECT_NEAR(m.duration_s(), 2.5, 1e-9) << name;
    EXPECT_DOUBLE_EQ(m.fps, 30.0);
  }
  o.duration_s = 10;
  EXPECT_EQ(MakeBasicMotion("kick", o).num_frames(), 301);
}

TEST(BasicMotions, BadOptionsAndUnknownNamesAreInputErrors) {
  BasicMotionOptions o;
  o.fps = 0;
  EXPECT_NE(testing::InputErrorMessage([&] { MakeBasicMotion("walk", o); }).find("BasicMotionOptions.fps = 0"), std::string::npos);
  o = {};
  o.duration_s = -1;
  EXPECT_NE(testing::InputErrorMessage([&] { MakeBasicMotion("walk", o); }).find("duration_s"), std::string::npos);
  o = {};
  o.variation = 0.5;
  EXPECT_NE(testing::InputErrorMessage([&] { MakeBasicMotion("walk", o); }).find("variation"), std::string::npos);
  const std::string e = testing::InputErrorMessage([] { MakeBasicMotion("moonwalk", {}); });
  EXPECT_NE(e.find("unknown basic motion 'moonwalk'"), std::string::npos) << e;
  for (const std::string& name : BasicMotionNames()) EXPECT_NE(e.find(name), std::string::npos) << e;
}

TEST(BasicMotions, ExpandMotionSpecs) {
  const std::vector<std::string> all = BasicMotionNames();
  EXPECT_EQ(ExpandMotionSpecs({"builtin:all"}), all);
  EXPECT_EQ(ExpandMotionSpecs({"builtin:walk"}), std::vector<std::string>{"walk"});
  std::vector<std::string> expected = {"/data/02_01.bvh", "kick"};
  expected.insert(expected.end(), all.begin(), all.end());
  expected.push_back("clip.fbx");
  EXPECT_EQ(ExpandMotionSpecs({"/data/02_01.bvh", "builtin:kick", "builtin:all", "clip.fbx"}), expected);
  EXPECT_TRUE(ExpandMotionSpecs({}).empty());
  for (const std::string& bad : {"builtin:moonwalk", "builtin:", "builtin:Walk"}) {
    const std::string e = testing::InputErrorMessage([&] { ExpandMotionSpecs({"walk.bvh", bad}); });
    EXPECT_NE(e.find(bad), std::string::npos) << e;
    EXPECT_NE(e.find("punch_leftright"), std::string::npos) << e;
    EXPECT_NE(e.find("builtin:all"), std::string::npos) << e;
  }
}

TEST(BasicMotions, WalkAdvancesAtWalkingSpeedAndRunFaster) {
  for (const auto& [name, speed] : {std::pair<std::string, double>{"walk", 1.3}, {"run", 3.0}}) {
    const Motion m = MakeBasicMotion(name, {});
    const Vec3d d = (m.frames.back().root_translation - m.frames.front().root_translation) * kUnit;
    EXPECT_NEAR(d.z(), speed * m.duration_s(), 0.05 * speed * m.duration_s()) << name;
    EXPECT_NEAR(d.x(), 0.0, 0.05) << name;
    // The path is centred on the origin.
    const Vec3d mid = (m.frames.back().root_translation + m.frames.front().root_translation) * kUnit;
    EXPECT_NEAR(mid.z(), 0.0, 1e-9) << name;
  }
}

TEST(BasicMotions, RotateMotionTurnsTheWalkingDirection) {
  const Motion walk = MakeBasicMotion("walk", {});
  const Motion turned = RotateMotion(walk, 90);
  const Vec3d d = turned.frames.back().root_translation - turned.frames.front().root_translation;
  EXPECT_GT(d.x(), 1.0 / kUnit);
  EXPECT_NEAR(d.z(), 0.0, 0.05 / kUnit);
  // Every joint turned: positions are the rotated originals; 4 x 90 degrees is the identity.
  const Quatd r(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitY()));
  const std::vector<Vec3d> a = JointPositionsAtFrame(walk, 17), b = JointPositionsAtFrame(turned, 17);
  for (size_t j = 0; j < a.size(); ++j) EXPECT_LT((r * a[j] - b[j]).norm(), 1e-9) << j;
  const Motion back = RotateMotion(RotateMotion(RotateMotion(turned, 90), 90), 90);
  const std::vector<Vec3d> c = JointPositionsAtFrame(back, 17);
  for (size_t j = 0; j < a.size(); ++j) EXPECT_LT((a[j] - c[j]).norm(), 1e-9) << j;
  // The facing option does the same.
  BasicMotionOptions o;
  o.facing_deg = 180;
  const Motion facing = MakeBasicMotion("walk", o);
  EXPECT_LT((facing.frames.back().root_translation - facing.frames.front().root_translation).z(), -1.0 / kUnit);
  // The toes point along the walking direction.
  const Vec3d toe = At(turned, 0, "LeftToeBase") - At(turned, 0, "LeftFoot");
  EXPECT_GT(toe.x(), std::abs(toe.z()));
}

TEST(BasicMotions, WalkIsPeriodic) {
  const double cycle = CycleSeconds(MakeBasicMotion("walk", {}));
  // At 40 frames per cycle, frame f + 40 is frame f one stride further on.
  BasicMotionOptions o;
  o.fps = 1.0 / (cycle / 40);  // 40 frames per cycle
  const Motion fine = MakeBasicMotion("walk", o);
  ASSERT_GT(fine.num_frames(), 45);
  const Vec3d stride = fine.frames[40].root_translation - fine.frames[0].root_translation;
  EXPECT_NEAR(stride.z() * kUnit, 1.3 * cycle, 0.01);
  for (int f = 0; f + 40 < fine.num_frames(); f += 3) {
    const std::vector<Vec3d> a = JointPositionsAtFrame(fine, f), b = JointPositionsAtFrame(fine, f + 40);
    for (size_t j = 0; j < a.size(); ++j) EXPECT_LT((a[j] + stride - b[j]).norm() * kUnit, 1e-3) << f << " " << j;
  }
}

TEST(BasicMotions, SeedsVaryDeterministically) {
  BasicMotionOptions a, b;
  a.seed = b.seed = 42;
  for (const std::string& name : BasicMotionNames()) {
    SCOPED_TRACE(name);
    const Motion m1 = MakeBasicMotion(name, a), m2 = MakeBasicMotion(name, b);
    ASSERT_EQ(m1.num_frames(), m2.num_frames());
    for (int f = 0; f < m1.num_frames(); ++f) {
      ASSERT_EQ(m1.frames[f].root_translation, m2.frames[f].root_translation);
      for (size_t j = 0; j < m1.frames[f].rotations.size(); ++j) {
        ASSERT_EQ(m1.frames[f].rotations[j].coeffs(), m2.frames[f].rotations[j].coeffs());
      }
    }
    // A different seed differs, but only a little.
    BasicMotionOptions c = a;
    c.seed = 43;
    c.duration_s = 1.0;
    a.duration_s = 1.0;
    const Motion m3 = MakeBasicMotion(name, c), m4 = MakeBasicMotion(name, a);
    a.duration_s = 0;
    double max_diff = 0;
    for (int f = 0; f < m3.num_frames(); ++f) {
      const auto p = JointPositionsAtFrame(m3, f), q = JointPositionsAtFrame(m4, f);
      for (size_t j = 0; j < p.size(); ++j) max_diff = std::max(max_diff, (p[j] - q[j]).norm() * kUnit);
    }
    EXPECT_GT(max_diff, 1e-3);
  }
}

TEST(BasicMotions, JumpRisesAboveStandingAndComesBack) {
  const Motion m = MakeBasicMotion("jump", {});
  const double stand = m.frames.front().root_translation.y() * kUnit;
  double top = -1e9, low = 1e9;
  for (const Pose& p : m.frames) {
    top = std::max(top, p.root_translation.y() * kUnit);
    low = std::min(low, p.root_translation.y() * kUnit);
  }
  EXPECT_GT(top, stand + 0.25);   // a 0.30 m jump
  EXPECT_LT(low, stand - 0.15);   // crouch
  EXPECT_NEAR(m.frames.back().root_translation.y() * kUnit, stand, 0.01);
  // Both feet leave the floor at the top.
  int apex = 0;
  for (int f = 0; f < m.num_frames(); ++f) {
    if (m.frames[f].root_translation.y() > m.frames[apex].root_translation.y()) apex = f;
  }
  const double ankle = 0.08 / kUnit;
  EXPECT_GT(At(m, apex, "LeftFoot").y(), ankle + 0.2 / kUnit);
  EXPECT_GT(At(m, apex, "RightFoot").y(), ankle + 0.2 / kUnit);
}

// Foot joints never go below their rest height (so the retargeter's floor is the stance foot),
// and a foot standing flat (ankle and ball at their rest heights) does not slide.
TEST(BasicMotions, FeetStayOnTheFloorWithoutSliding) {
  for (const std::string& name : BasicMotionNames()) {
    SCOPED_TRACE(name);
    const Motion m = MakeBasicMotion(name, {});
    const auto rest = JointPositions(RestWorldFromJoint(m.skeleton));
    double lowest = 1e9;
    double worst_slide = 0;
    int flat_frames = 0;
    for (const auto& [ankle_name, ball_name] : {std::pair<std::string, std::string>{"LeftFoot", "LeftToeBase"},
                                                 {"RightFoot", "RightToeBase"}}) {
      const int ankle = m.skeleton.FindJoint(ankle_name), ball = m.skeleton.FindJoint(ball_name);
      auto flat = [&](const std::vector<Vec3d>& p) {
        return std::abs(p[ankle].y() - rest[ankle].y()) * kUnit < 0.002 &&
               std::abs(p[ball].y() - rest[ball].y()) * kUnit < 0.002;
      };
      for (int f = 0; f < m.num_frames(); ++f) {
        const std::vector<Vec3d> p = JointPositionsAtFrame(m, f);
        lowest = std::min({lowest, (p[ankle].y() - rest[ankle].y()) * kUnit, (p[ball].y() - rest[ball].y()) * kUnit});
        if (f + 1 == m.num_frames()) continue;
        const std::vector<Vec3d> q = JointPositionsAtFrame(m, f + 1);
        if (!flat(p) || !flat(q)) continue;
        ++flat_frames;
        for (int j : {ankle, ball}) {
          worst_slide = std::max(worst_slide, Vec2d(q[j].x() - p[j].x(), q[j].z() - p[j].z()).norm() * kUnit);
        }
      }
    }
    EXPECT_GT(lowest, -1e-3);
    EXPECT_LT(lowest, 1e-3);  // some foot touches the floor
    EXPECT_GT(flat_frames, 5);
    EXPECT_LT(worst_slide, 0.002) << "metres per frame";
  }
}

TEST(BasicMotions, RetargetOntoSyntheticActorKeepsFeetOnTheFloor) {
  const Actor actor = SyntheticCmuActor();
  const auto rest = JointPositions(RestWorldFromJoint(actor.skeleton));
  for (const std::string& name : BasicMotionNames()) {
    SCOPED_TRACE(name);
    const Motion source = MakeBasicMotion(name, {});
    RetargetSummary summary;
    const Motion out = RetargetMotion({}, source, actor, &summary);
    ASSERT_EQ(out.num_frames(), source.num_frames());
    EXPECT_EQ(summary.source_convention, "cmu_mb");
    EXPECT_EQ(summary.mapped.size(), 31u);
    // Actor legs 0.82 m, built-in legs 0.82 m / 0.0564.
    EXPECT_NEAR(summary.scale, kUnit, 0.005);
    EXPECT_NEAR(summary.floor_offset, 0.0, 0.035);  // the rigs' pelvis heights differ by 3 cm
    double lowest = 1e9;
    for (int f = 0; f < out.num_frames(); ++f) {
      const auto p = JointPositionsAtFrame(out, f);
      for (const char* foot : {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"}) {
        const int j = actor.skeleton.FindJoint(foot);
        lowest = std::min(lowest, p[j].y() - rest[j].y());
      }
      const int head = actor.skeleton.FindJoint("Head"), hips = actor.skeleton.FindJoint("Hips");
      EXPECT_GT(p[head].y(), p[hips].y() + 0.3) << "frame " << f;
    }
    EXPECT_NEAR(lowest, 0.0, 1e-6);
    // Standing frames keep the actor's standing height (within the motion's knee bend).
    if (name != "jump" && name != "hop") {
      const int hips = actor.skeleton.FindJoint("Hips");
      EXPECT_NEAR(JointPositionsAtFrame(out, 0)[hips].y(), rest[hips].y(), 0.10);
    }
  }
}

TEST(BasicMotions, BvhRoundTrip) {
  const Motion m = MakeBasicMotion("punch", {});
  const auto path = testing::TempDir("basic_motions") / "punch.bvh";
  WriteBvh(path, m);
  const Motion back = ImportMotion({}, path);
  ASSERT_EQ(back.num_frames(), m.num_frames());
  for (int f = 0; f < m.num_frames(); f += 7) {
    const auto a = JointPositionsAtFrame(m, f), b = JointPositionsAtFrame(back, f);
    for (const std::string& joint : {"Hips", "LeftHand", "RightHand", "Head", "LeftFoot", "RightToeBase"}) {
      const int ja = m.skeleton.FindJoint(joint), jb = back.skeleton.FindJoint(joint);
      ASSERT_GE(jb, 0) << joint;
      EXPECT_LT((a[ja] - b[jb]).norm(), 1e-3) << joint << " frame " << f;
    }
  }
}

}  // namespace
}  // namespace vbc
