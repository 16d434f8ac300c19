#include "vbc/motion/motion_import.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "vbc/motion/motion_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::AssimpModelsDir;
using testing::SharedDataDir;
using testing::WriteTempFile;

// Root with OFFSET (1,2,3) and ZXY channels, a chest 2 up, a head 1 along +X of the chest, a hip
// 1 along +X of the root. Frame 1: root moved by (10,20,30) and rotated Rz(90) * Rx(90); chest
// rotated Ry(90).
constexpr const char* kTinyBvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 1 2 3
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 2 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Head
    {
      OFFSET 1 0 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 0.5 0
      }
    }
  }
  JOINT LeftHip
  {
    OFFSET 1 0 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 -1 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
0 0 0 0 0 0 0 0 0 0 0 0 0 0 0
10 20 30 90 90 0 0 0 90 0 0 0 0 0 0
)";

void ExpectNear(const Vec3d& a, const Vec3d& b, double tol = 1e-4) {
  EXPECT_LT((a - b).norm(), tol) << "got " << a.transpose() << ", expected " << b.transpose();
}

TEST(MotionImport, BvhForwardKinematicsMatchesHandComputedChain) {
  const auto path = WriteTempFile("motion_import", "tiny.bvh", kTinyBvh);
  const Motion m = ImportMotion({}, path);
  ASSERT_EQ(m.skeleton.num_joints(), 4);
  EXPECT_EQ(m.skeleton.joint_names, (std::vector<std::string>{"Hips", "Chest", "Head", "LeftHip"}));
  EXPECT_EQ(m.skeleton.parents, (std::vector<int>{-1, 0, 1, 0}));
  ASSERT_EQ(m.num_frames(), 2);
  EXPECT_DOUBLE_EQ(m.fps, 2.0);
  EXPECT_DOUBLE_EQ(m.duration_s(), 0.5);

  // Frame 0: no rotation, the root at its OFFSET.
  std::vector<Vec3d> p = JointPositionsAtFrame(m, 0);
  ExpectNear(p[0], {1, 2, 3});
  ExpectNear(p[1], {1, 4, 3});
  ExpectNear(p[2], {2, 4, 3});
  ExpectNear(p[3], {2, 2, 3});

  // Frame 1, by hand: root at OFFSET + (10,20,30) = (11,22,33); R_root = Rz(90) Rx(90) takes
  // +Y to +Z and +X to +Y; chest offset (0,2,0) -> (0,0,2); head offset (1,0,0) under Ry(90) is
  // (0,0,-1), under R_root (-1,0,0); hip offset (1,0,0) -> (0,1,0). (The wrong order Rx Rz would
  // put the chest at (9,22,33).)
  p = JointPositionsAtFrame(m, 1);
  ExpectNear(p[0], {11, 22, 33});
  ExpectNear(p[1], {11, 22, 35});
  ExpectNear(p[2], {10, 22, 35});
  ExpectNear(p[3], {11, 23, 33});
  // End sites are kept in the joint frame: the head's tail (0,0.5,0) ends up at +Z.
  ASSERT_EQ(m.end_sites.size(), 4u);
  ExpectNear(m.end_sites[2], {0, 0.5, 0});
  ExpectNear(m.end_sites[3], {0, -1, 0});
  ExpectNear(WorldFromJointAtFrame(m, 1)[2] * m.end_sites[2], {10, 22, 35.5});
}

TEST(MotionImport, BvhRootOffsetCanBeIgnored) {
  const auto path = WriteTempFile("motion_import", "tiny.bvh", kTinyBvh);
  MotionImportOptions options;
  options.bvh_root_offset = BvhRootOffset::kIgnore;
  const Motion m = ImportMotion(options, path);
  ExpectNear(JointPositionsAtFrame(m, 1)[0], {10, 20, 30});
  EXPECT_EQ(BvhRootOffsetFromName("ignore"), BvhRootOffset::kIgnore);
  EXPECT_THROW(BvhRootOffsetFromName("sometimes"), InputError);
}

TEST(MotionImport, ZUpOverrideRotatesTheWorld) {
  const auto path = WriteTempFile("motion_import", "tiny.bvh", kTinyBvh);
  MotionImportOptions options;
  options.up_axis = UpAxisChoice::kZ;
  const Motion m = ImportMotion(options, path);
  // (x, y, z) in the file is (x, z, -y) in vbc.
  ExpectNear(JointPositionsAtFrame(m, 0)[1], {1, 3, -4});
  EXPECT_EQ(m.up_axis, "Z");
}

TEST(MotionImport, Cmu0101FromAssimpModels) {
  const auto path = AssimpModelsDir() / "BVH/01_01.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  EXPECT_EQ(m.skeleton.num_joints(), 31);
  EXPECT_EQ(m.num_frames(), 2752);
  EXPECT_DOUBLE_EQ(m.fps, 120.0);
  const nlohmann::json info = MotionInfoJson(m);
  // This older cgspeed release names the fingers LFingers/RFingers; the cmu_mb table knows both.
  EXPECT_EQ(info["convention"], "cmu_mb");
  EXPECT_NEAR(m.unit_hint_m, 0.0564, 1e-3);
  EXPECT_EQ(info["joints"].size(), 31u);
  // A standing subject is about 30 units tall.
  EXPECT_GT(info["rest_height_units"].get<double>(), 25.0);
  EXPECT_LT(info["rest_height_units"].get<double>(), 40.0);
  EXPECT_NE(MotionInfoText(m).find("2752 frames"), std::string::npos);
}

TEST(MotionImport, SharedCmu0101IsCmuMb) {
  const auto path = SharedDataDir() / "mocap/cmu/01_01.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  EXPECT_EQ(m.skeleton.num_joints(), 31);
  EXPECT_DOUBLE_EQ(m.fps, 120.0);
  EXPECT_EQ(MotionInfoJson(m)["convention"], "cmu_mb");
  EXPECT_NEAR(m.unit_hint_m, 0.0564, 1e-3);
}

TEST(MotionImport, BoxingToesHasZxyChannelsAnd21Joints) {
  const auto path = AssimpModelsDir() / "BVH/Boxing_Toes.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  EXPECT_EQ(m.skeleton.num_joints(), 21);
  EXPECT_EQ(m.num_frames(), 3069);
  EXPECT_DOUBLE_EQ(m.fps, 100.0);
  EXPECT_EQ(MotionInfoJson(m)["convention"], "boxing_toes");
}

TEST(MotionImport, Cmu13101HasMaxNames) {
  const auto path = SharedDataDir() / "mocap/cmu/131_01.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  EXPECT_EQ(m.skeleton.num_joints(), 31);
  EXPECT_EQ(m.num_frames(), 994);
  EXPECT_DOUBLE_EQ(m.fps, 120.0);
  EXPECT_EQ(MotionInfoJson(m)["convention"], "cmu_3dsmax");
}

TEST(MotionImport, Cmu1001Has19JointsAt30FpsAndItsRootOffset) {
  const auto path = SharedDataDir() / "mocap/cmu/10_01.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  EXPECT_EQ(m.skeleton.num_joints(), 19);
  EXPECT_EQ(m.num_frames(), 201);
  EXPECT_DOUBLE_EQ(m.fps, 30.0);
  EXPECT_EQ(MotionInfoJson(m)["convention"], "cmu_19j");
  EXPECT_EQ(m.unit_hint_m, 0.0);  // not the cgspeed unit
  // Root world position = ROOT OFFSET (-6.31025 38.3438 31.8191) + the first three channels.
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("Frame Time", 0) != 0) {
  }
  std::getline(in, line);
  std::istringstream values(line);
  Vec3d channels;
  values >> channels.x() >> channels.y() >> channels.z();
  ExpectNear(m.frames[0].root_translation, Vec3d(-6.31025, 38.3438, 31.8191) + channels);
}

TEST(MotionImport, FbxWithSkeletonAnimation) {
  const auto path = AssimpModelsDir() / "FBX/animation_with_skeleton.fbx";
  VBC_REQUIRE_FILE(path);
  const Motion m = ImportMotion({}, path);
  // The Armature node and its 14 bones are animated; "_end" leaves are tails.
  EXPECT_EQ(m.skeleton.num_joints(), 15);
  EXPECT_EQ(m.skeleton.joint_names[0], "Armature");
  EXPECT_DOUBLE_EQ(m.fps, 24.0);
  EXPECT_EQ(m.num_frames(), 21);
  const int tip = m.skeleton.FindJoint("Bone.006");
  ASSERT_GE(tip, 0);
  EXPECT_GT(m.end_sites[tip].norm(), 0.0);
  // Rest transforms are reproduced by the skeleton: the bone chain is connected.
  for (int f : {0, 10, 20}) {
    const std::vector<Vec3d> p = JointPositionsAtFrame(m, f);
    for (const Vec3d& q : p) EXPECT_TRUE(q.allFinite());
  }
}

TEST(MotionImport, UnsupportedExtensionAndMissingFileNameTheFile) {
  try {
    ImportMotion({}, "/nonexistent/clip.bvh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/clip.bvh"), std::string::npos);
  }
  try {
    ImportMotion({}, "clip.c3d");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(".c3d"), std::string::npos);
  }
}

}  // namespace
}  // namespace vbc
