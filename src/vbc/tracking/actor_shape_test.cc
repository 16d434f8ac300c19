// Actor shapes and the shape step of actor fitting, with known answers: scale 1 is the identity,
// a length scale scales its bones and nothing else, a girth scale moves the skin away from the
// bone, and the shape step recovers the limb scales of an actor filmed in known poses.
#include <gtest/gtest.h>

#include "vbc/tracking/actor_fit.h"
#include "vbc/tracking/actor_shape.h"
#include "vbc/tracking/tracking_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::BuiltinOnActor;
using testing::ObservationOf;
using testing::RenderMasks;
using testing::RingCameras;

using ActorFitTest = testing::SampleActorTest;
using ActorShapeTest = testing::SampleActorTest;

Vec3d RestJoint(const Actor& actor, CanonicalJoint c) {
  return RestWorldFromJoint(actor.skeleton)[actor.canonical_joints[static_cast<int>(c)]].translation();
}

double Bone(const Actor& actor, CanonicalJoint a, CanonicalJoint b) {
  return (RestJoint(actor, a) - RestJoint(actor, b)).norm();
}

TEST_F(ActorShapeTest, ScaleOneIsTheIdentity) {
  const Actor& actor = *actor_;
  const ActorShaper shaper(actor, "sample");
  const Actor same = shaper.Shaped(ActorShape{});
  ASSERT_EQ(same.mesh.num_vertices(), actor.mesh.num_vertices());
  double max_position = 0, max_normal = 0;
  for (int v = 0; v < actor.mesh.num_vertices(); ++v) {
    max_position = std::max(max_position, static_cast<double>((same.mesh.positions[v] - actor.mesh.positions[v]).norm()));
    max_normal = std::max(max_normal, static_cast<double>((same.mesh.normals[v] - actor.mesh.normals[v]).norm()));
  }
  EXPECT_LT(max_position, 1e-5);
  EXPECT_LT(max_normal, 1e-3);
  for (int j = 0; j < actor.skeleton.num_joints(); ++j)
    EXPECT_LT((same.skeleton.rest_offsets[j] - actor.skeleton.rest_offsets[j]).norm(), 1e-9) << j;
  EXPECT_EQ(same.vertex_parts, actor.vertex_parts);
  EXPECT_EQ(same.head_faces, actor.head_faces);
}

TEST_F(ActorShapeTest, LengthAndGirthScalesDoWhatTheySay) {
  const Actor& actor = *actor_;
  using C = CanonicalJoint;
  const ActorShaper shaper(actor, "sample");
  ActorShape shape;
  shape.length(LengthGroup::kUpperArm) = 1.2;
  shape.length(LengthGroup::kShin) = 0.85;
  shape.girth(GirthGroup::kArms) = 1.3;
  const Actor shaped = shaper.Shaped(shape);
  // Bones of a scaled segment scale; the others keep their length.
  EXPECT_NEAR(Bone(shaped, C::kLeftShoulder, C::kLeftElbow), 1.2 * Bone(actor, C::kLeftShoulder, C::kLeftElbow), 1e-6);
  EXPECT_NEAR(Bone(shaped, C::kRightShoulder, C::kRightElbow), 1.2 * Bone(actor, C::kRightShoulder, C::kRightElbow), 1e-6);
  EXPECT_NEAR(Bone(shaped, C::kLeftKnee, C::kLeftAnkle), 0.85 * Bone(actor, C::kLeftKnee, C::kLeftAnkle), 1e-6);
  EXPECT_NEAR(Bone(shaped, C::kLeftElbow, C::kLeftWrist), Bone(actor, C::kLeftElbow, C::kLeftWrist), 1e-6);
  EXPECT_NEAR(Bone(shaped, C::kLeftHip, C::kLeftKnee), Bone(actor, C::kLeftHip, C::kLeftKnee), 1e-6);
  EXPECT_NEAR(Bone(shaped, C::kPelvis, C::kNeck), Bone(actor, C::kPelvis, C::kNeck), 1e-6);
  // Feet stay on the floor; the shorter shins lower the pelvis by what they lost.
  EXPECT_NEAR(BoundingBox(shaped.mesh.positions).min.y(), BoundingBox(actor.mesh.positions).min.y(), 1e-5);
  const double lost = 0.15 * Bone(actor, C::kLeftKnee, C::kLeftAnkle);
  EXPECT_NEAR(RestJoint(actor, C::kPelvis).y() - RestJoint(shaped, C::kPelvis).y(), lost, 0.1 * lost);
  // The middle of the upper arm: its skin 1.3 x as far from the bone (the blend with the
  // neighbouring parts' weights lowers it a little).
  const Vec3d a0 = RestJoint(actor, C::kLeftShoulder), b0 = RestJoint(actor, C::kLeftElbow);
  const Vec3d a1 = RestJoint(shaped, C::kLeftShoulder), b1 = RestJoint(shaped, C::kLeftElbow);
  double before = 0, after = 0;
  int count = 0;
  for (int v = 0; v < actor.mesh.num_vertices(); ++v) {
    if (actor.vertex_parts[v] != static_cast<uint8_t>(BodyPart::kLeftUpperArm)) continue;
    const Vec3d p0 = actor.mesh.positions[v].cast<double>(), p1 = shaped.mesh.positions[v].cast<double>();
    const double t = (p0 - a0).dot(b0 - a0) / (b0 - a0).squaredNorm();
    if (t < 0.35 || t > 0.65) continue;
    before += (p0 - a0 - t * (b0 - a0)).norm();
    const double t1 = (p1 - a1).dot(b1 - a1) / (b1 - a1).squaredNorm();
    after += (p1 - a1 - t1 * (b1 - a1)).norm();
    ++count;
  }
  ASSERT_GT(count, 20);
  EXPECT_NEAR(after / before, 1.3, 0.05);
  EXPECT_EQ(shaped.metadata["actor_fit"]["shape"]["length"]["upper_arm"].get<double>(), 1.2);
}

TEST_F(ActorShapeTest, ATemplateWithoutCanonicalJointsIsRefused) {
  const Actor& actor = *actor_;
  Actor broken = actor;
  broken.canonical_joints[static_cast<int>(CanonicalJoint::kRightKnee)] = -1;
  const std::string message = vbc::testing::InputErrorMessage([&] { ActorShaper(broken, "template.glb"); });
  EXPECT_NE(message.find("template.glb"), std::string::npos) << message;
  EXPECT_NE(message.find("right_knee"), std::string::npos) << message;
}

// Masks of the actor with arms 1.15x and legs 0.9x in three known poses: the shape step started
// from the template recovers the limbs' scales.
TEST_F(ActorFitTest, TheShapeStepRecoversLimbScalesInKnownPoses) {
  const Actor& actor = *actor_;
  const std::vector<Camera> cameras = RingCameras(6, 240, 180);
  const ActorShaper shaper(actor, "sample");
  ActorShape truth;
  truth.length(LengthGroup::kUpperArm) = truth.length(LengthGroup::kForearm) = 1.15;
  truth.length(LengthGroup::kThigh) = truth.length(LengthGroup::kShin) = 0.9;
  const Actor filmed = shaper.Shaped(truth);
  const PoseParameterization param = MakePoseParameterization(actor);
  ShapePoses poses;
  poses.shape = truth;
  std::vector<FrameObservation> observations;
  for (const auto& [motion, frame] : {std::pair<const char*, int>{"walk", 8}, {"punch", 12}, {"kick", 14}}) {
    const Pose on_template = BuiltinOnActor(actor, motion).frames[frame];
    const std::vector<double> x = PoseForSkeleton(actor, param, actor.skeleton, filmed.skeleton,
                                                  ParametersFromPose(param, on_template));
    poses.x.push_back(x);
    observations.push_back(ObservationOf(RenderMasks(filmed, cameras, PoseFromParameters(param, x.data(), RestPose(actor.skeleton))), 4));
  }
  ActorFitOptions options;
  options.refit_solver_iterations = 0;  // the poses are the true ones
  options.final_step = 0.006;
  options.max_evaluations = 300;
  const ShapeObjective objective(options, shaper, cameras, observations, poses);
  const double at_truth = objective.Mismatch(truth), at_template = objective.Mismatch(ActorShape{});
  EXPECT_LT(at_truth, 0.05);
  EXPECT_GT(at_template, at_truth + 0.02);
  ActorShape shape;
  int evaluations = 0;
  OptimizeShape(options, objective, &shape, &evaluations);
  for (LengthGroup g : {LengthGroup::kUpperArm, LengthGroup::kForearm, LengthGroup::kThigh, LengthGroup::kShin})
    EXPECT_NEAR(shape.length(g), truth.length(g), 0.05) << LengthGroupName(g);
  EXPECT_LT(objective.Mismatch(shape), at_truth + 0.01);
  EXPECT_LE(evaluations, options.max_evaluations);
}

// The height search finds a filmed person 8% shorter than the template from global searches alone
// (the shape step, from poses tracked with the template's height, would not).
TEST_F(ActorFitTest, TheHeightSearchFindsAShorterPerson) {
  const Actor& actor = *actor_;
  const std::vector<Camera> cameras = RingCameras(6, 160, 120);
  const ActorShaper shaper(actor, "sample");
  ActorShape truth;
  for (int k = 0; k < kNumLengthGroups; ++k) truth.scales[k] = 0.92;
  const Actor filmed = shaper.Shaped(truth);
  std::vector<FrameObservation> observations;
  observations.push_back(ObservationOf(RenderMasks(filmed, cameras, BuiltinOnActor(filmed, "punch").frames[12]), 4));
  ActorFitOptions options;
  options.height_factors = {0.92, 1.0, 1.08};
  options.tracker.search_orientations = 4;  // the punch faces +Z: one of them
  ActorShape shape;
  ActorFitResult result;
  int calls = 0;
  SearchHeight(options, shaper, cameras, observations, [&] { ++calls; }, &shape, &result);
  EXPECT_EQ(result.height_factor, 0.92);
  ASSERT_EQ(result.height_mismatch.size(), 3u);
  EXPECT_LT(result.height_mismatch[0], result.height_mismatch[1]);
  EXPECT_LT(result.height_mismatch[1], result.height_mismatch[2]);
  EXPECT_NEAR(shape.length(LengthGroup::kSpine), 0.92, 1e-12);
  EXPECT_EQ(result.poses.x.size(), observations.size());
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace vbc
