// `vbc actor fit`, bad input: a template without canonical joints, a database without masks, a
// capture in which no camera sees the actor; each an error naming the file. (The fit itself on a
// small capture: fit_actor_e2e_test.cc, labelled slow.)
#include "vbc/pipeline/fit_actor.h"

#include <gtest/gtest.h>

#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/tracking/tracking_test_util.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

using FitActorTest = testing::SampleActorTest;

FitActorOptions Quick() {
  FitActorOptions o;
  o.frames = 2;
  o.fit.rounds = 1;
  o.quiet = true;
  return o;
}

TEST_F(FitActorTest, ATemplateWithoutCanonicalJointsIsRefused) {
  const Actor& actor = *actor_;
  const fs::path db_folder = testing::CaptureSmallDatabase(actor, "fit_broken", {"builtin:wave"});
  Actor broken = actor;
  broken.canonical_joints[static_cast<int>(CanonicalJoint::kLeftWrist)] = -1;
  Actor fitted;
  const std::string message = testing::InputErrorMessage([&] { FitActor(Quick(), broken, "broken.glb", db_folder, &fitted); });
  EXPECT_NE(message.find("broken.glb"), std::string::npos) << message;
  EXPECT_NE(message.find("left_wrist"), std::string::npos) << message;
}

TEST_F(FitActorTest, ADatabaseWithoutMasksOrInWhichNoCameraSeesTheActorIsAnError) {
  const Actor& actor = *actor_;
  const fs::path db_folder = testing::CaptureSmallDatabase(actor, "fit_nomasks", {"builtin:wave"});
  Actor fitted;
  testing::OverwriteMasks(db_folder, -1, 255);  // every mask the whole image: no segmentation
  const std::string unsegmented = testing::InputErrorMessage([&] { FitActor(Quick(), actor, "sample", db_folder, &fitted); });
  EXPECT_NE(unsegmented.find(db_folder.string()), std::string::npos) << unsegmented;
  EXPECT_NE(unsegmented.find("has no masks"), std::string::npos) << unsegmented;
  testing::OverwriteMasks(db_folder, -1, 0);  // segmented, but the actor in no camera
  const std::string unseen = testing::InputErrorMessage([&] { FitActor(Quick(), actor, "sample", db_folder, &fitted); });
  EXPECT_NE(unseen.find(db_folder.string()), std::string::npos) << unseen;
  EXPECT_NE(unseen.find("no camera sees the actor"), std::string::npos) << unseen;
}

}  // namespace
}  // namespace vbc
