// `vbc actor fit` end to end on a small untracked capture of the sample actor with arms 1.15x and
// legs 0.9x, fitted from the unscaled template: the fitted actor explains the silhouettes better
// than the template, its legs are nearer the filmed ones, and it tracks the database. (About two
// minutes: labelled slow.)
#include "vbc/pipeline/fit_actor.h"

#include <gtest/gtest.h>

#include "vbc/actor/actor_gltf.h"
#include "vbc/pipeline/pipeline_test_util.h"
#include "vbc/pipeline/track_database.h"
#include "vbc/tracking/tracking_test_util.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

// Rest length of the left leg: hip to knee to ankle.
double LegLength(const Actor& actor) {
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  const auto at = [&](CanonicalJoint c) { return rest[actor.canonical_joints[static_cast<int>(c)]].translation(); };
  return (at(CanonicalJoint::kLeftHip) - at(CanonicalJoint::kLeftKnee)).norm() +
         (at(CanonicalJoint::kLeftKnee) - at(CanonicalJoint::kLeftAnkle)).norm();
}

TEST(FitActor, AFittedTemplateExplainsAScaledActorBetterAndTracksIt) {
  const Actor* actor_ptr = testing::SampleActorOrNull();
  if (actor_ptr == nullptr) GTEST_SKIP() << "human.zae absent (assimp-testmodels)";
  const Actor& actor = *actor_ptr;
  ActorShape truth;
  truth.length(LengthGroup::kUpperArm) = truth.length(LengthGroup::kForearm) = 1.15;
  truth.length(LengthGroup::kThigh) = truth.length(LengthGroup::kShin) = 0.9;
  const Actor filmed = ActorShaper(actor, "sample").Shaped(truth);
  const fs::path db_folder = testing::CaptureSmallDatabase(filmed, "fit_scaled", {"builtin:walk", "builtin:punch"});
  const fs::path template_file = db_folder.parent_path() / "template.glb";
  SaveActorGlb(actor, template_file);

  FitActorOptions options;
  options.frames = 4;
  options.fit.rounds = 2;
  options.quiet = true;
  options.actor_file = template_file;
  options.output = db_folder.parent_path() / "fitted.glb";
  const FitActorSummary summary = FitActorToDatabase(options, db_folder);
  EXPECT_EQ(summary.frames.size(), 4u);
  EXPECT_GT(summary.iou_after, summary.iou_before + 0.01);
  for (double s : summary.shape.scales) {
    EXPECT_GE(s, options.fit.min_scale);
    EXPECT_LE(s, options.fit.max_scale);
  }

  // The written actor is a normal vbc actor carrying its fit; its legs are nearer the filmed ones.
  const Actor fitted = LoadActorGlb(options.output);
  EXPECT_EQ(fitted.mesh.num_vertices(), actor.mesh.num_vertices());
  EXPECT_NEAR(fitted.metadata["actor_fit"]["shape"]["length"]["shin"].get<double>(), summary.shape.length(LengthGroup::kShin), 1e-9);
  EXPECT_LT(std::abs(LegLength(fitted) - LegLength(filmed)), std::abs(LegLength(actor) - LegLength(filmed)));
  // It tracks the database.
  TrackDatabaseOptions track;
  track.actor_file = options.output;
  track.sequences = {"punch_dir000"};
  track.quiet = true;
  const TrackDatabaseSummary tracked = TrackDatabase(track, db_folder);
  ASSERT_EQ(tracked.sequences.size(), 1u);
  EXPECT_GT(tracked.sequences[0].mean_confidence, 0.85);
}

}  // namespace
}  // namespace vbc
