// Tests of the tracking stage with known answers: parameters round-trip, joint limits admit true
// motion, Jacobians match finite differences, the model's silhouette is the rasterizer's, and a
// perturbed pose is recovered from masks alone.
#include <gtest/gtest.h>

#include <random>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/motion/motion_import.h"
#include "vbc/tracking/articulated_model.h"
#include "vbc/tracking/frame_tracker.h"
#include "vbc/tracking/initialization.h"
#include "vbc/tracking/pose_parameters.h"
#include "vbc/tracking/sequence_tracker.h"
#include "vbc/tracking/tracking_test_util.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

using testing::BuiltinOnActor;
using testing::MeanJointErrorCm;
using testing::ObservationOf;
using testing::RenderMasks;
using testing::RingCameras;

#define REQUIRE_ACTOR()                                                         \
  const Actor* actor_ptr = testing::SampleActorOrNull();                        \
  if (actor_ptr == nullptr) GTEST_SKIP() << "human.zae absent (assimp-testmodels)"; \
  const Actor& actor = *actor_ptr

TEST(PoseParameters, RoundTripKeepsEveryJoint) {
  REQUIRE_ACTOR();
  const PoseParameterization param = MakePoseParameterization(actor);
  EXPECT_GE(param.free_joints.size(), 16u);
  const Motion motion = BuiltinOnActor(actor, "kick");
  for (int f = 0; f < motion.num_frames(); f += 7) {
    const Pose& pose = motion.frames[f];
    const std::vector<double> x = ParametersFromPose(param, pose);
    const Pose back = PoseFromParameters(param, x.data(), pose);
    EXPECT_LT(MeanJointErrorCm(actor, pose, back), 1e-6) << f;
  }
}

TEST(PoseParameters, TruePosesOfTheBuiltinMotionsLieWithinTheLimits) {
  REQUIRE_ACTOR();
  const PoseParameterization param = MakePoseParameterization(actor);
  for (const std::string& name : BasicMotionNames()) {
    const Motion motion = BuiltinOnActor(actor, name);
    int violations = 0;
    for (const Pose& pose : motion.frames) violations += CountLimitViolations(param, pose);
    EXPECT_EQ(violations, 0) << name;
  }
}

// The hinges' flexion limits are of the bend from a straight limb: another rig, whose rest pose
// bends the elbows more (0.81 rad against the sample actor's 0.65), admits the same motions' bends,
// its straight arms included, and no rig folds an elbow through its upper arm.
TEST(PoseParameters, HingeFlexionsOfCmuMotionsOnTheSharedActorLieWithinTheLimits) {
  const std::filesystem::path actor_file = testing::SharedDataDir() / "actors/mh-male-casual/actor.glb";
  VBC_REQUIRE_FILE(actor_file);
  const Actor actor = LoadActor(actor_file);
  const PoseParameterization param = MakePoseParameterization(actor);
  for (const char* clip : {"02_01", "02_03", "02_05", "144_05"}) {
    const std::filesystem::path bvh = testing::SharedDataDir() / "mocap/cmu" / (std::string(clip) + ".bvh");
    VBC_REQUIRE_FILE(bvh);
    const Motion motion = RetargetMotion(RetargetOptions{}, ImportMotion({}, bvh), actor);
    // The hinges' flexions (their sideways bends do leave the limits on this rig, up to 0.25
    // rad: the hinge axis comes from the rest's forearm, not from the CMU skeleton's elbow).
    int violations = 0;
    for (int f = 0; f < motion.num_frames(); f += 4) {
      const std::vector<double> x = ParametersFromPose(param, motion.frames[f]);
      for (size_t k = 0; k < param.free_joints.size(); ++k) {
        if (param.limit_names[k] != "elbow" && param.limit_names[k] != "knee") continue;
        const double flexion = x[PoseParameterization::RotationOffset(static_cast<int>(k))];
        violations += flexion < param.limits[k].lower.x() || flexion > param.limits[k].upper.x();
      }
    }
    EXPECT_EQ(violations, 0) << clip;
  }
  for (const Actor* a : {&actor, testing::SampleActorOrNull()}) {
    if (a == nullptr) continue;
    const PoseParameterization p = MakePoseParameterization(*a);
    for (size_t k = 0; k < p.free_joints.size(); ++k) {
      if (p.limit_names[k] != "elbow") continue;
      // The most a flexion can add to the rest's bend keeps the elbow short of folding flat.
      std::vector<double> x = ParametersFromPose(p, RestPose(a->skeleton));
      x[PoseParameterization::RotationOffset(static_cast<int>(k))] = 10;
      ClampToLimits(p, &x);
      const Pose pose = PoseFromParameters(p, x.data(), RestPose(a->skeleton));
      const std::vector<Vec3d> joints = JointPositions(ForwardKinematics(a->skeleton, pose));
      const int elbow = p.free_joints[k];
      const bool left = elbow == a->canonical_joints[static_cast<int>(CanonicalJoint::kLeftElbow)];
      const int shoulder = a->canonical_joints[static_cast<int>(left ? CanonicalJoint::kLeftShoulder : CanonicalJoint::kRightShoulder)];
      const int wrist = a->canonical_joints[static_cast<int>(left ? CanonicalJoint::kLeftWrist : CanonicalJoint::kRightWrist)];
      const Vec3d upper = joints[elbow] - joints[shoulder], lower = joints[wrist] - joints[elbow];
      const double bend = std::acos(std::clamp(upper.normalized().dot(lower.normalized()), -1.0, 1.0));
      EXPECT_NEAR(bend, 2.65, 0.05) << a->name << " " << a->skeleton.joint_names[elbow];
    }
  }
}

TEST(ArticulatedModel, JacobiansMatchFiniteDifferences) {
  REQUIRE_ACTOR();
  const PoseParameterization param = MakePoseParameterization(actor);
  const ArticulatedModel model(actor, param);
  const Pose base = BuiltinOnActor(actor, "punch").frames[10];
  std::vector<double> x = ParametersFromPose(param, base);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  for (size_t i = 3; i < x.size(); ++i) x[i] += u(rng);
  const int np = model.num_parameters();
  ModelState state;
  model.Evaluate(x.data(), base, &state);
  std::vector<double> jac(3 * np);
  const double h = 1e-6;
  double worst = 0;
  auto check = [&](bool joint, int index) {
    const Vec3d p = joint ? model.Joint(state, index, jac.data()) : model.Vertex(state, index, jac.data());
    (void)p;
    for (int k = 0; k < np; ++k) {
      std::vector<double> xp = x, xm = x;
      xp[k] += h;
      xm[k] -= h;
      ModelState sp, sm;
      model.Evaluate(xp.data(), base, &sp);
      model.Evaluate(xm.data(), base, &sm);
      const Vec3d d = joint ? Vec3d((model.Joint(sp, index) - model.Joint(sm, index)) / (2 * h))
                            : Vec3d((model.Vertex(sp, index) - model.Vertex(sm, index)) / (2 * h));
      for (int a = 0; a < 3; ++a) worst = std::max(worst, std::abs(d[a] - jac[a * np + k]));
    }
  };
  for (int v = 0; v < actor.mesh.num_vertices(); v += 997) check(false, v);
  for (int c = 0; c < kNumCanonicalJoints; ++c) check(true, actor.canonical_joints[c]);
  EXPECT_LT(worst, 1e-6);
}

TEST(FrameTracker, ModelSilhouetteMatchesTheRasterizersMask) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(4, 320, 240);
  const FrameTracker tracker(TrackerOptions{}, actor, cameras);
  const Pose pose = BuiltinOnActor(actor, "walk").frames[5];
  const FrameObservation o = ObservationOf(RenderMasks(actor, cameras, pose), 4);
  double mean = 0;
  const std::vector<double> iou = tracker.SilhouetteIou(o, pose, &mean);
  // Only the outline's pixels can differ (the mask is 2x2 supersampled, the IoU one sample).
  for (double v : iou) EXPECT_GT(v, 0.94);
  EXPECT_GT(mean, 0.96);
}

// `truth`'s parameters, the root moved up to 4 cm and every rotation turned up to `rotation_rad`
// (uniform, seeded).
std::vector<double> Perturbed(const PoseParameterization& param, const Pose& truth, double rotation_rad, unsigned seed) {
  std::vector<double> x = ParametersFromPose(param, truth);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 3; ++i) x[i] += 0.04 * u(rng);
  for (size_t i = 3; i < x.size(); ++i) x[i] += rotation_rad * u(rng);
  return x;
}

TEST(FrameTracker, RecoversAPerturbedPoseFromMasks) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(8, 320, 240);
  TrackerOptions options;
  options.flow_points_per_camera = 0;
  const FrameTracker tracker(options, actor, cameras);
  const PoseParameterization& param = tracker.parameterization();
  for (const char* name : {"walk", "punch", "kick"}) {
    const Motion motion = BuiltinOnActor(actor, name);
    const Pose truth = motion.frames[motion.num_frames() / 3];
    const FrameObservation o = ObservationOf(RenderMasks(actor, cameras, truth), 4);
    const std::vector<double> x = Perturbed(param, truth, 0.12, 7);
    const double before = MeanJointErrorCm(actor, truth, PoseFromParameters(param, x.data(), truth));
    const FrameFit fit = tracker.Fit(o, x, nullptr, {});
    double worst = 0;
    const double after = MeanJointErrorCm(actor, truth, fit.pose, &worst);
    std::printf("%s: joint error %.2f cm -> %.2f cm (max %.2f), IoU %.3f, %d iterations\n", name, before, after, worst, fit.mean_iou, fit.iterations);
    EXPECT_LT(after, 1.5) << name;
    EXPECT_LT(worst, 5.0) << name;
    EXPECT_EQ(CountLimitViolations(param, fit.pose, 1e-9), 0) << name;
  }
}

// Keypoints alone (a capture without masks): the canonical joints of a pose, projected.
FrameObservation KeypointsOf(const Actor& actor, const std::vector<Camera>& cameras, const Pose& pose, const Vec2d& offset) {
  FrameObservation o;
  o.masks.resize(cameras.size());
  o.gray.resize(cameras.size());
  const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, pose);
  for (size_t c = 0; c < cameras.size(); ++c) {
    for (int j : actor.canonical_joints) {
      Vec2d pixel;
      if (cameras[c].Project(world[j].translation(), &pixel)) o.keypoints.push_back({static_cast<int>(c), true, j, pixel + offset, 0.9});
    }
  }
  return o;
}

TEST(FrameTracker, KeypointsAloneJudgeAndPlaceAPose) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(4, 320, 240);
  TrackerOptions options;
  options.flow_points_per_camera = 0;
  const FrameTracker tracker(options, actor, cameras);
  const Motion motion = BuiltinOnActor(actor, "punch");
  const Pose truth = motion.frames[motion.num_frames() / 3];
  // Known answers: exact keypoints agree 1, keypoints one sigma off exp(-1/2), none -1.
  EXPECT_NEAR(tracker.KeypointAgreement(KeypointsOf(actor, cameras, truth, Vec2d::Zero()), truth), 1, 1e-9);
  const Vec2d sigma_off(options.keypoint_sigma_px * 0.6, options.keypoint_sigma_px * 0.8);
  EXPECT_NEAR(tracker.KeypointAgreement(KeypointsOf(actor, cameras, truth, sigma_off), truth), std::exp(-0.5), 1e-9);
  FrameObservation none;
  none.masks.resize(cameras.size());
  EXPECT_EQ(tracker.KeypointAgreement(none, truth), -1);
  // Without masks the fit follows the keypoints, and mean_iou reports their agreement.
  const FrameObservation o = KeypointsOf(actor, cameras, truth, Vec2d::Zero());
  EXPECT_EQ(o.CamerasWithMasks(), 0);
  EXPECT_EQ(o.CamerasSeeing(), 4);
  const PoseParameterization& param = tracker.parameterization();
  const std::vector<double> x = Perturbed(param, truth, 0.1, 3);
  const double before = MeanJointErrorCm(actor, truth, PoseFromParameters(param, x.data(), truth));
  const FrameFit fit = tracker.Fit(o, x, nullptr, {});
  const double after = MeanJointErrorCm(actor, truth, fit.pose);
  EXPECT_LT(after, 0.5 * before);
  EXPECT_LT(after, 2.0);
  EXPECT_GT(fit.mean_iou, 0.9);
  EXPECT_NEAR(fit.mean_iou, tracker.KeypointAgreement(o, fit.pose), 1e-12);
}

TEST(FrameTracker, JointLimitsHoldWhenStartedOutsideThem) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(4, 160, 120);
  TrackerOptions options;
  options.flow_points_per_camera = 0;
  options.outer_iterations = 1;
  const FrameTracker tracker(options, actor, cameras);
  const PoseParameterization& param = tracker.parameterization();
  const Pose truth = BuiltinOnActor(actor, "walk").frames[0];
  const FrameObservation o = ObservationOf(RenderMasks(actor, cameras, truth), 4);
  std::vector<double> x = ParametersFromPose(param, truth);
  for (size_t k = 0; k < param.free_joints.size(); ++k) {
    if (param.limit_names[k] == "knee") x[PoseParameterization::RotationOffset(static_cast<int>(k))] = -1.5;  // bent forward
  }
  const FrameFit fit = tracker.Fit(o, x, nullptr, {});
  EXPECT_EQ(CountLimitViolations(param, fit.pose, 1e-9), 0);
}

TEST(SequenceTracker, FindsTheActorAndReportsAFrameWithoutMasks) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(8, 240, 180);
  TrackerOptions options;
  options.flow_points_per_camera = 0;
  const FrameTracker tracker(options, actor, cameras);
  Motion motion = BuiltinOnActor(actor, "walk");
  // Turned away from +Z so that the search has to find the orientation.
  for (Pose& p : motion.frames) {
    p.rotations[0] = Quatd(Eigen::AngleAxisd(2.3, Vec3d::UnitY())) * p.rotations[0];
  }
  const int n = 5, blank = 2;
  const ObservationSource source = [&](int f) {
    std::vector<cv::Mat> masks = RenderMasks(actor, cameras, motion.frames[f]);
    if (f == blank) {
      for (cv::Mat& m : masks) m.setTo(0);
    }
    return ObservationOf(masks, 4);
  };
  // One run: `on_frame` sees the forward pass's frames (the first n calls), then the backward
  // pass's verdicts.
  std::vector<TrackedFrame> forward;
  int calls = 0;
  const std::vector<TrackedFrame> frames = TrackSequence(tracker, n, source, [&](const TrackedFrame& f) {
    if (calls++ < n) forward.push_back(f);
  });
  ASSERT_EQ(frames.size(), static_cast<size_t>(n));
  EXPECT_EQ(calls, 2 * n);
  ASSERT_EQ(forward.size(), static_cast<size_t>(n));
  // Initialized by the global search, unless the backward pass fitted it better from frame 1.
  EXPECT_TRUE(frames[0].status == FrameStatus::kInitialized || frames[0].status == FrameStatus::kRevised)
      << FrameStatusName(frames[0].status);
  EXPECT_EQ(frames[blank].status, FrameStatus::kUnobserved);
  EXPECT_EQ(frames[blank].confidence, 0);
  EXPECT_NE(frames[blank].note.find("0 of 8 cameras"), std::string::npos) << frames[blank].note;
  // The search finds where the body is and which way it faces: the trunk and the legs within 4 cm
  // (2.5 px at this size). (Arms
  // hanging beside the trunk are where a silhouette-only start can still go wrong; the tracker
  // reports such frames by their IoU.)
  using C = CanonicalJoint;
  for (int f = 0; f < n; ++f) {
    if (f == blank) continue;
    const std::vector<Rigid3d> a = ForwardKinematics(actor.skeleton, frames[f].fit.pose);
    const std::vector<Rigid3d> b = ForwardKinematics(actor.skeleton, motion.frames[f]);
    for (C c : {C::kPelvis, C::kChest, C::kNeck, C::kHead, C::kLeftHip, C::kLeftKnee, C::kLeftAnkle,
                C::kRightHip, C::kRightKnee, C::kRightAnkle}) {
      const int j = actor.canonical_joints[static_cast<int>(c)];
      EXPECT_LT(100 * (a[j].translation() - b[j].translation()).norm(), 4.0) << "frame " << f << " " << CanonicalJointName(c);
    }
    EXPECT_GT(frames[f].confidence, 0.85) << f;
  }

  // The backward pass keeps a frame's forward fit unless it fits better, or as well and with
  // colours closer to the appearance model, and says so.
  const std::vector<TrackedFrame>& both = frames;
  for (int f = 0; f < n; ++f) {
    EXPECT_GE(both[f].confidence, forward[f].confidence - options.revise_iou_tie - 1e-9) << f;
    if (both[f].status == FrameStatus::kRevised) {
      const bool by_colour = both[f].note.find("colour difference") != std::string::npos;
      if (!by_colour) EXPECT_GT(both[f].confidence, forward[f].confidence) << f;
      EXPECT_NE(both[f].note.find("from the next time step"), std::string::npos) << both[f].note;
    } else {
      EXPECT_EQ(both[f].status, forward[f].status) << f;
    }
  }
}

// Masks the actor explains less well than his renderings (here dilated: a fitted template before a
// real person's masks) lower the thresholds with them: the time steps are tracked, not each one
// re-initialized by the global search because its IoU is below the studio's usual.
TEST(SequenceTracker, ThresholdsFollowTheIouTheMasksAllow) {
  REQUIRE_ACTOR();
  const std::vector<Camera> cameras = RingCameras(6, 240, 180);
  TrackerOptions options;
  options.flow_points_per_camera = 0;
  options.backward_pass = false;
  const FrameTracker tracker(options, actor, cameras);
  const Motion motion = BuiltinOnActor(actor, "walk");
  const int n = 6;
  const cv::Mat grow = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  const ObservationSource source = [&](int f) {
    std::vector<cv::Mat> masks = RenderMasks(actor, cameras, motion.frames[f]);
    for (cv::Mat& m : masks) cv::dilate(m, m, grow);
    return ObservationOf(masks, 4);
  };
  const std::vector<TrackedFrame> frames = TrackSequence(tracker, n, source, {});
  ASSERT_EQ(frames.size(), static_cast<size_t>(n));
  const int pelvis = actor.canonical_joints[static_cast<int>(CanonicalJoint::kPelvis)];
  for (int f = 0; f < n; ++f) {
    EXPECT_LT(frames[f].confidence, options.limb_search_iou) << f;  // below the studio's threshold
    if (f > 0) EXPECT_EQ(frames[f].status, FrameStatus::kTracked) << f << ": " << frames[f].note;
    const Vec3d a = ForwardKinematics(actor.skeleton, frames[f].fit.pose)[pelvis].translation();
    const Vec3d b = ForwardKinematics(actor.skeleton, motion.frames[f])[pelvis].translation();
    EXPECT_LT(100 * (a - b).norm(), 4.0) << f;
  }
}

}  // namespace
}  // namespace vbc
