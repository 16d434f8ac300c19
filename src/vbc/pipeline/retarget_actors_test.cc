// Retargeting onto the real actors keeps their shoulders and hips where their rest poses have
// them: the clavicles and hip links move from their own rest, not along the source skeleton's
// directions (which raised the sample actor's shoulders 14 cm and moved the shared actor's hip
// joints 9 cm inside its pelvis).
#include <gtest/gtest.h>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/motion/basic_motions.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/retarget.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

// Worst displacement over the clip of the shoulder joints (in the chest joint's frame) and the
// hip joints (in the pelvis' frame) from where the actor's rest pose has them.
void ExpectLinksKeptAtRest(const Actor& actor, const Motion& motion, const std::string& what) {
  SCOPED_TRACE(what);
  const Skeleton& s = actor.skeleton;
  const Motion out = RetargetMotion({}, motion, actor);
  const std::vector<Rigid3d> rest = RestWorldFromJoint(s);
  using C = CanonicalJoint;
  auto joint = [&](C c) { return actor.canonical_joints[static_cast<int>(c)]; };
  const std::pair<C, C> links[] = {{C::kChest, C::kLeftShoulder}, {C::kChest, C::kRightShoulder},
                                   {C::kPelvis, C::kLeftHip}, {C::kPelvis, C::kRightHip}};
  for (const auto& [base, end] : links) {
    const Vec3d at_rest = rest[joint(base)].inverse() * rest[joint(end)].translation();
    double worst = 0;
    for (int f = 0; f < out.num_frames(); f += 5) {
      const std::vector<Rigid3d> world = ForwardKinematics(s, out.frames[f]);
      worst = std::max(worst, (world[joint(base)].inverse() * world[joint(end)].translation() - at_rest).norm());
    }
    // Shoulders move a little with the source's own clavicle motion; hips not at all.
    EXPECT_LT(worst, base == C::kChest ? 0.04 : 0.005) << CanonicalJointName(end);
  }
}

TEST(RetargetActors, SampleAndSharedActorsKeepTheirShouldersAndHips) {
  const fs::path cmu = testing::AssimpModelsDir() / "BVH/01_01.bvh";
  std::vector<std::pair<std::string, Actor>> actors;
  if (fs::exists(SampleActorOptions{}.mesh_file)) actors.emplace_back("sample", BuildSampleActor(SampleActorOptions{}, nullptr));
  const fs::path shared = testing::SharedDataDir() / "actors/mh-male-casual/actor.glb";
  if (fs::exists(shared)) actors.emplace_back("mh-male-casual", LoadActor(shared));
  if (actors.empty()) GTEST_SKIP() << "no actor (assimp-testmodels and the shared data absent)";
  for (const auto& [name, actor] : actors) {
    ExpectLinksKeptAtRest(actor, MakeBasicMotion("walk", {}), name + ", builtin walk");
    if (fs::exists(cmu)) ExpectLinksKeptAtRest(actor, ImportMotion({}, cmu), name + ", CMU 01_01");
  }
}

}  // namespace
}  // namespace vbc
