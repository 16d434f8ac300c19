#include "vbc/motion/retarget.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vbc/motion/basic_motions.h"
#include "vbc/motion/joint_map.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/motion_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::AssimpModelsDir;
using testing::SharedDataDir;
using testing::SyntheticCmuActor;

// Debian's 01_01.bvh and 01_03.bvh (an older cgspeed MB release) name the finger joints
// LFingers/RFingers (the cmu_mb table knows them; this explicit map checks that explicit entries
// win and agree with it). The shared-data 01_01.bvh says LeftHandIndex1.
const std::map<std::string, std::string> kOldCgspeedFingers = {{"LFingers", "LeftHandIndex1"},
                                                               {"RFingers", "RightHandIndex1"}};

const std::vector<std::string> kFeet = {"LeftFoot", "RightFoot", "LeftToeBase", "RightToeBase"};

// Properties every retargeted clip must have on the synthetic actor.
void CheckRetargeted(const Motion& out, const Actor& actor, const RetargetSummary& summary,
                     const std::string& what) {
  SCOPED_TRACE(what);
  const Skeleton& s = actor.skeleton;
  const std::vector<Vec3d> rest = JointPositions(RestWorldFromJoint(s));
  std::vector<double> bone(s.num_joints(), 0.0);
  for (int j = 1; j < s.num_joints(); ++j) bone[j] = (rest[j] - rest[s.parents[j]]).norm();
  double lowest = 1e300;  // min over frames and feet of height above rest height
  double worst_bone = 0;
  for (int f = 0; f < out.num_frames(); ++f) {
    const std::vector<Vec3d> p = JointPositionsAtFrame(out, f);
    for (int j = 1; j < s.num_joints(); ++j) {
      worst_bone = std::max(worst_bone, std::abs((p[j] - p[s.parents[j]]).norm() - bone[j]));
    }
    for (const std::string& name : kFeet) {
      const int k = s.FindJoint(name);
      lowest = std::min(lowest, p[k].y() - rest[k].y());
    }
  }
  EXPECT_LT(worst_bone, 1e-6);
  EXPECT_NEAR(lowest, 0.0, 1e-6);
  EXPECT_EQ(summary.frames, out.num_frames());
  EXPECT_GT(summary.scale, 0.0);
}

Vec3d At(const Motion& m, int frame, const std::string& joint) {
  return JointPositionsAtFrame(m, frame)[m.skeleton.FindJoint(joint)];
}

TEST(Retarget, Cmu0101OntoSyntheticAPoseActor) {
  const auto path = AssimpModelsDir() / "BVH/01_01.bvh";
  VBC_REQUIRE_FILE(path);
  const Motion source = ImportMotion({}, path);
  const Actor actor = SyntheticCmuActor();
  RetargetSummary summary;
  RetargetOptions options;
  options.joint_map = kOldCgspeedFingers;
  const Motion out = RetargetMotion(options, source, actor, &summary);
  ASSERT_EQ(out.num_frames(), source.num_frames());
  EXPECT_EQ(out.skeleton.joint_names, actor.skeleton.joint_names);
  EXPECT_EQ(summary.source_convention, "cmu_mb");
  EXPECT_EQ(summary.mapped.size(), 31u);
  EXPECT_TRUE(summary.unmapped_actor_joints.empty());
  // Actor legs 0.82 m; CMU legs ~15 units of 0.0564 m.
  EXPECT_NEAR(summary.scale, 0.0564, 0.015);
  CheckRetargeted(out, actor, summary, "01_01");

  // Frame 0 is a T-pose, standing: head above hips above ankles, arms sideways (horizontal).
  EXPECT_GT(At(out, 0, "Head").y(), At(out, 0, "Hips").y() + 0.4);
  EXPECT_GT(At(out, 0, "Hips").y(), At(out, 0, "LeftFoot").y() + 0.6);
  EXPECT_GT(At(out, 0, "Hips").y(), At(out, 0, "RightFoot").y() + 0.6);
  for (const char* side : {"Left", "Right"}) {
    const Vec3d upper_arm = At(out, 0, std::string(side) + "ForeArm") - At(out, 0, std::string(side) + "Arm");
    const double elevation = std::asin(upper_arm.normalized().y()) * 180 / M_PI;
    EXPECT_LT(std::abs(elevation), 15.0) << side << " upper arm elevation " << elevation << " deg";
  }
  // The arms point away from the body on their own side.
  EXPECT_GT((At(out, 0, "LeftHand") - At(out, 0, "RightHand")).norm(), 1.2);
  EXPECT_NE(summary.ToText().find("31 joints mapped"), std::string::npos);
  EXPECT_EQ(summary.ToJson()["frames"], out.num_frames());
}

TEST(Retarget, ShouldersAndHipsStayWhereTheActorsRestHasThemWhateverTheSourcesLinks) {
  // The built-in skeleton roots its clavicles at the chest joint, 48 degrees up; the synthetic
  // actor's are level beside the neck. Aligning the clavicle bones' directions would lift the
  // actor's shoulders about 11 cm toward its ears; their motion from rest is transferred instead.
  const Actor actor = SyntheticCmuActor();
  const Skeleton& s = actor.skeleton;
  const std::vector<Vec3d> rest = JointPositions(RestWorldFromJoint(s));
  const int chest = s.FindJoint("Spine1"), neck = s.FindJoint("Neck");
  const int left = s.FindJoint("LeftArm"), right = s.FindJoint("RightArm");
  const double rest_height = rest[left].y() - rest[chest].y();
  const double rest_width = (rest[left] - rest[right]).norm();
  for (const std::string& name : {"walk", "punch", "wave"}) {
    SCOPED_TRACE(name);
    const Motion out = RetargetMotion({}, MakeBasicMotion(name, {}), actor);
    double worst_height = 0, worst_width = 0;
    for (int f = 0; f < out.num_frames(); ++f) {
      const std::vector<Vec3d> p = JointPositionsAtFrame(out, f);
      const Vec3d up = (p[neck] - p[chest]).normalized();
      for (int shoulder : {left, right}) {
        worst_height = std::max(worst_height, std::abs((p[shoulder] - p[chest]).dot(up) - rest_height));
      }
      worst_width = std::max(worst_width, std::abs((p[left] - p[right]).norm() - rest_width));
    }
    EXPECT_LT(worst_height, 0.03);
    EXPECT_LT(worst_width, 0.03);
  }
  // The hip joints stay where the actor's rest pelvis has them (the pelvis is rigid).
  const int hips = s.FindJoint("Hips"), left_hip = s.FindJoint("LeftUpLeg");
  const Vec3d rest_hip = RestWorldFromJoint(s)[hips].inverse() * rest[left_hip];
  const Motion walk = RetargetMotion({}, MakeBasicMotion("walk", {}), actor);
  double worst_hip = 0;
  for (int f = 0; f < walk.num_frames(); ++f) {
    const std::vector<Rigid3d> world = ForwardKinematics(s, walk.frames[f]);
    const Vec3d hip = world[hips].inverse() * world[left_hip].translation();
    worst_hip = std::max(worst_hip, (hip - rest_hip).norm());
  }
  EXPECT_LT(worst_hip, 0.01);
}

TEST(Retarget, IdentityWhenSourceIsTheActorItself) {
  // A clip on the actor's own skeleton retargets onto itself unchanged (up to the floor shift).
  const Actor actor = SyntheticCmuActor(3);
  Motion m;
  m.source = "self";
  m.skeleton = actor.skeleton;
  m.fps = 30;
  for (int f = 0; f < 5; ++f) {
    Pose p = RestPose(m.skeleton);
    p.rotations[m.skeleton.FindJoint("LeftForeArm")] = Quatd(Eigen::AngleAxisd(0.2 * f, Vec3d::UnitX()));
    p.rotations[0] = Quatd(Eigen::AngleAxisd(0.1 * f, Vec3d::UnitY()));
    m.frames.push_back(p);
  }
  RetargetSummary summary;
  RetargetOptions options;
  options.place_on_floor = false;
  const Motion out = RetargetMotion(options, m, actor, &summary);
  EXPECT_NEAR(summary.scale, 1.0, 1e-12);
  for (int f = 0; f < 5; ++f) {
    const std::vector<Vec3d> a = JointPositionsAtFrame(m, f), b = JointPositionsAtFrame(out, f);
    for (size_t j = 0; j < a.size(); ++j) {
      EXPECT_LT((a[j] + Vec3d(0, summary.floor_offset, 0) - b[j]).norm(), 1e-9) << f << " " << j;
    }
  }
  EXPECT_EQ(summary.floor_offset, 0.0);
}

TEST(Retarget, OtherConventionsOntoSyntheticActor) {
  const Actor actor = SyntheticCmuActor();
  int tried = 0;
  for (const auto& path : {AssimpModelsDir() / "BVH/Boxing_Toes.bvh", SharedDataDir() / "mocap/cmu/10_01.bvh",
                           SharedDataDir() / "mocap/cmu/131_01.bvh"}) {
    if (!std::filesystem::exists(path)) continue;
    ++tried;
    const Motion source = ImportMotion({}, path);
    RetargetSummary summary;
    const Motion out = RetargetMotion({}, source, actor, &summary);
    CheckRetargeted(out, actor, summary, path.filename().string());
    // Mid-clip the actor is upright: head above hips above both ankles.
    const int f = out.num_frames() / 2;
    EXPECT_GT(At(out, f, "Head").y(), At(out, f, "Hips").y());
    EXPECT_GT(At(out, f, "Hips").y(), At(out, f, "LeftFoot").y());
    EXPECT_GT(At(out, f, "Hips").y(), At(out, f, "RightFoot").y());
  }
  if (tried == 0) GTEST_SKIP() << "no clip present";
}

TEST(Retarget, UnknownJointsAreListedAndAnExplicitMapFixesThem) {
  const auto path = AssimpModelsDir() / "BVH/01_01.bvh";
  VBC_REQUIRE_FILE(path);
  Motion source = ImportMotion({}, path);
  source.frames.resize(50);
  Skeleton& s = source.skeleton;
  s.joint_names[s.FindJoint("LThumb")] = "Thumb_L";
  s.joint_names[s.FindJoint("RThumb")] = "Thumb_R";
  s.joint_names[s.FindJoint("LeftForeArm")] = "Elbow_L";
  const Actor actor = SyntheticCmuActor();
  RetargetOptions options;
  options.joint_map = kOldCgspeedFingers;
  try {
    RetargetMotion(options, source, actor);
    FAIL() << "unknown joints accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("Thumb_L"), std::string::npos) << m;
    EXPECT_NE(m.find("Thumb_R"), std::string::npos) << m;
    EXPECT_NE(m.find("Elbow_L"), std::string::npos) << m;
    EXPECT_NE(m.find(path.string()), std::string::npos) << m;
  }
  // Ignoring the elbow leaves a canonical joint missing: named in the message.
  options.joint_map.insert({{"Thumb_L", "LThumb"}, {"Thumb_R", ""}, {"Elbow_L", ""}});
  try {
    RetargetMotion(options, source, actor);
    FAIL() << "missing canonical joint accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LeftForeArm (left_elbow)"), std::string::npos) << e.what();
  }
  // A joint map file maps it properly.
  const auto map_path = testing::TempDir("retarget") / "map.json";
  WriteJsonFile(map_path, {{"Thumb_L", "LThumb"}, {"Thumb_R", ""}, {"Elbow_L", "LeftForeArm"}});
  options.joint_map = ReadJointMap(map_path);
  options.joint_map.insert(kOldCgspeedFingers.begin(), kOldCgspeedFingers.end());
  RetargetSummary summary;
  const Motion out = RetargetMotion(options, source, actor, &summary);
  CheckRetargeted(out, actor, summary, "explicit map");
  EXPECT_NE(std::find(summary.ignored_source_joints.begin(), summary.ignored_source_joints.end(), "Thumb_R"),
            summary.ignored_source_joints.end());
}

TEST(Retarget, JointMapFileErrorsNameTheFile) {
  const auto dir = testing::TempDir("retarget");
  WriteJsonFile(dir / "bad_hub.json", {{"Foo", "Elbow"}});
  try {
    ReadJointMap(dir / "bad_hub.json");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_hub.json"), std::string::npos) << m;
    EXPECT_NE(m.find("'Elbow' is not a hub joint name"), std::string::npos) << m;
  }
  WriteJsonFile(dir / "bad_type.json", {{"Foo", 3}});
  EXPECT_THROW(ReadJointMap(dir / "bad_type.json"), InputError);
  WriteJsonFile(dir / "array.json", nlohmann::json::array({1, 2}));
  EXPECT_THROW(ReadJointMap(dir / "array.json"), InputError);
}

TEST(Retarget, ScaleAndFloorCanBeDisabled) {
  const auto path = AssimpModelsDir() / "BVH/01_01.bvh";
  VBC_REQUIRE_FILE(path);
  Motion source = ImportMotion({}, path);
  source.frames.resize(20);
  RetargetOptions options;
  options.joint_map = kOldCgspeedFingers;
  options.scale_by_leg_length = false;
  options.place_on_floor = false;
  RetargetSummary summary;
  const Motion out = RetargetMotion(options, source, SyntheticCmuActor(), &summary);
  EXPECT_DOUBLE_EQ(summary.scale, source.unit_hint_m);
  EXPECT_EQ(summary.floor_offset, 0.0);
  EXPECT_LT((At(out, 5, "Hips") - source.unit_hint_m * JointPositionsAtFrame(source, 5)[0]).norm(), 1e-9);
  options.fixed_scale = -1;
  EXPECT_THROW(RetargetMotion(options, source, SyntheticCmuActor()), InputError);
}

TEST(Retarget, RealActorWhenPresent) {
  const auto path = SharedDataDir() / "actors/mh-male-casual/actor.glb";
  VBC_REQUIRE_FILE(path);
  GTEST_SKIP() << "the actor importer (actor stage) is not written yet; " << path
               << " cannot be loaded from the motion stage";
}

}  // namespace
}  // namespace vbc
