// The colour term and its appearance model: bilinear sampling, what the cameras agree on at the
// true pose, how the reference follows, Jacobians against finite differences, and that the term
// prefers the true forearm to one the masks cannot tell from it.
#include "vbc/tracking/surface_colours.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <random>

#include "vbc/tracking/energy_terms.h"
#include "vbc/tracking/visibility.h"
#include "vbc/tracking/tracking_test_util.h"

namespace vbc {
namespace {

using testing::BuiltinOnActor;
using testing::RenderMasks;
using testing::RingCameras;
using testing::SampleActorTest;

// A colour per body part (BGR in [0, 1]): each part plainly its own.
Vec3f PartColour(int part) {
  const float hue = static_cast<float>((part * 37) % 180) / 180.0f;
  return Vec3f(0.25f + 0.6f * hue, 0.85f - 0.5f * hue, 0.3f + 0.4f * std::abs(std::sin(7.0f * hue)));
}

// The actor painted by body part over a grey background, as 8-bit images per camera.
std::vector<cv::Mat> RenderPartColours(const Actor& actor, const std::vector<Camera>& cameras, const Pose& pose) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  std::vector<cv::Mat> images;
  for (const Camera& camera : cameras) {
    RasterOptions options;
    options.compute_coverage = false;
    RasterBuffers buffers;
    Rasterize(options, camera, positions, actor.mesh.faces, actor.face_parts, &buffers);
    cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(128, 128, 128));
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const uint8_t label = buffers.labels[buffers.Index(x, y)];
        if (label == kNoRasterLabel) continue;
        const Vec3f c = 255.0f * PartColour(label);
        image.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]), cv::saturate_cast<uchar>(c[2]));
      }
    }
    images.push_back(image);
  }
  return images;
}

FrameObservation ColourObservation(const Actor& actor, const std::vector<Camera>& cameras, const Pose& pose,
                                   double blur_px) {
  FrameObservation o = testing::ObservationOf(RenderMasks(actor, cameras, pose), 4);
  for (const cv::Mat& image : RenderPartColours(actor, cameras, pose)) o.colour.push_back(ColourImage(image, blur_px));
  return o;
}

// The known sample vertices every camera sees at `pose` (of `parts` only, when given).
std::vector<ColourSample> VisibleSamples(const FrameTracker& tracker, const Pose& pose, const SurfaceColours& colours,
                                         const std::vector<BodyPart>& parts = {}) {
  const Actor& actor = tracker.actor();
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  std::vector<ColourSample> samples;
  for (size_t c = 0; c < tracker.cameras().size(); ++c) {
    const RasterBuffers buffers = RasterizeDepth(tracker.cameras()[c], positions, actor.mesh.faces);
    for (const ColourSample& s : tracker.VisibleColourSamples(static_cast<int>(c), positions, buffers, colours)) {
      const auto part = static_cast<BodyPart>(actor.vertex_parts[s.vertex]);
      if (parts.empty() || std::find(parts.begin(), parts.end(), part) != parts.end()) samples.push_back(s);
    }
  }
  return samples;
}

// 0.5 x the sum of the term's squared residuals at `x`.
double Cost(const ColourTerm& term, const std::vector<double>& x) {
  std::vector<double> r(term.num_residuals());
  const double* params[] = {x.data()};
  term.Evaluate(params, r.data(), nullptr);
  double cost = 0;
  for (double v : r) cost += 0.5 * v * v;
  return cost;
}

TEST(SurfaceColours, SampleColourIsBilinearWithItsDerivative) {
  cv::Mat image(4, 4, CV_32FC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) image.at<cv::Vec3f>(y, x) = cv::Vec3f(x, y, x * y);
  Vec3d colour;
  Eigen::Matrix<double, 3, 2> gradient;
  ASSERT_TRUE(SampleColour(image, Vec2d(1.25, 2.5), &colour, &gradient));
  EXPECT_NEAR(colour[0], 1.25, 1e-9);
  EXPECT_NEAR(colour[1], 2.5, 1e-9);
  EXPECT_NEAR(colour[2], 1.25 * 2.5, 1e-9);  // bilinear is exact for x y
  EXPECT_NEAR(gradient(0, 0), 1, 1e-9);
  EXPECT_NEAR(gradient(1, 1), 1, 1e-9);
  EXPECT_NEAR(gradient(2, 0), 2.5, 1e-9);
  EXPECT_NEAR(gradient(2, 1), 1.25, 1e-9);
  EXPECT_FALSE(SampleColour(image, Vec2d(-0.5, 1), &colour, nullptr));
  EXPECT_FALSE(SampleColour(image, Vec2d(1, 3.5), &colour, nullptr));
}

TEST(SurfaceColours, UpdateFollowsAgreeingColoursAndKeepsDisagreeingOnes) {
  SurfaceColours model;
  model.colour = {Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0.5f, 0.5f, 0.5f), Vec3f::Zero()};
  model.known = {1, 1, 0};
  SurfaceColours observed;
  observed.colour = {Vec3f(0.6f, 0.5f, 0.4f), Vec3f(0.9f, 0.5f, 0.5f), Vec3f(0.2f, 0.3f, 0.4f)};
  observed.known = {1, 1, 1};
  UpdateSurfaceColours(observed, 0.5, 0.15, &model);
  EXPECT_NEAR(model.colour[0][0], 0.55, 1e-6);  // followed halfway
  EXPECT_NEAR(model.colour[0][2], 0.45, 1e-6);
  EXPECT_NEAR(model.colour[1][0], 0.5, 1e-6);   // 0.4 away: a misfit, kept
  EXPECT_NEAR(model.colour[2][1], 0.3, 1e-6);   // first seen: taken
  EXPECT_EQ(model.NumKnown(), 3);
  SurfaceColours empty;
  UpdateSurfaceColours(observed, 0.5, 0.15, &empty);
  EXPECT_EQ(empty.NumKnown(), 3);
}

class ColourTermTest : public SampleActorTest {
 protected:
  // `punch` frame 12 filmed by a ring of 8 cameras with the body parts' colours (blurred by
  // 2 px), and the appearance model learned at the true pose.
  void FilmPunch() {
    cameras_ = RingCameras(8, 640, 480);
    tracker_ = std::make_unique<FrameTracker>(TrackerOptions{}, *actor_, cameras_);
    truth_ = BuiltinOnActor(*actor_, "punch").frames[12];
    observation_ = ColourObservation(*actor_, cameras_, truth_, 2.0);
    model_ = ObserveSurfaceColours(*tracker_, observation_, truth_, 0.15);
  }
  // The true pose's parameters with the right elbow bent by `bend` rad (within its limits).
  std::vector<double> ElbowBent(double bend) const {
    const PoseParameterization& param = tracker_->parameterization();
    const int elbow = param.block_of_joint[actor_->canonical_joints[static_cast<int>(CanonicalJoint::kRightElbow)]];
    EXPECT_GE(elbow, 0);
    std::vector<double> x = ParametersFromPose(param, truth_);
    x[PoseParameterization::RotationOffset(elbow)] += bend;
    ClampToLimits(param, &x);
    return x;
  }
  Pose PoseOf(const std::vector<double>& x) const {
    return PoseFromParameters(tracker_->parameterization(), x.data(), tracker_->base());
  }

  std::vector<Camera> cameras_;
  std::unique_ptr<FrameTracker> tracker_;
  Pose truth_;
  FrameObservation observation_;
  SurfaceColours model_;
};

// What the backward pass's tie-break reads: a forearm fitted to the wrong place shows colours
// that differ from the appearance model learned at the true pose.
TEST_F(ColourTermTest, AMovedForearmMismatchesTheAppearanceModel) {
  FilmPunch();
  const double at_truth = ColourMismatch(*tracker_, observation_, truth_, model_);
  EXPECT_GE(at_truth, 0);
  EXPECT_LT(at_truth, 0.05);  // each camera's blurred colour against the cameras' median
  EXPECT_EQ(ColourMismatch(*tracker_, observation_, truth_, SurfaceColours{}), -1);
  for (double bend : {-0.5, 0.5}) {
    const double mismatch = ColourMismatch(*tracker_, observation_, PoseOf(ElbowBent(bend)), model_);
    std::printf("colour mismatch: true pose %.4f, elbow bent by %+.1f rad %.4f\n", at_truth, bend, mismatch);
    // The tie-break of the backward pass (TrackerOptions::revise_colour_gain) prefers the truth:
    // the forearm is a few percent of the vertices the cameras see.
    EXPECT_GT((1 - TrackerOptions{}.revise_colour_gain) * mismatch, at_truth) << "elbow bent by " << bend;
  }
}

TEST_F(ColourTermTest, CamerasAgreeOnTheSurfaceAtTheTruePose) {
  const Actor& actor = *actor_;
  const std::vector<Camera> cameras = RingCameras(8, 640, 480);
  const FrameTracker tracker(TrackerOptions{}, actor, cameras);
  const Pose truth = BuiltinOnActor(actor, "walk").frames[8];
  const FrameObservation o = ColourObservation(actor, cameras, truth, 1.0);
  const SurfaceColours colours = ObserveSurfaceColours(tracker, o, truth, 0.15);
  ASSERT_EQ(colours.colour.size(), tracker.sample_vertices().size());
  // Most sampled vertices are seen by two cameras; those known have their part's colour (a
  // vertex on a part's border may take its neighbour's).
  EXPECT_GT(colours.NumKnown(), 0.5 * colours.colour.size());
  int right = 0;
  for (size_t i = 0; i < colours.colour.size(); ++i) {
    if (!colours.known[i]) continue;
    const Vec3f expected = PartColour(actor.vertex_parts[tracker.sample_vertices()[i]]);
    right += (colours.colour[i] - expected).cwiseAbs().maxCoeff() < 0.05;
  }
  std::printf("%d of %zu sampled vertices known, %d with their part's colour\n", colours.NumKnown(), colours.colour.size(), right);
  EXPECT_GT(right, 0.85 * colours.NumKnown());
}

TEST_F(ColourTermTest, JacobiansMatchFiniteDifferences) {
  const Actor& actor = *actor_;
  const std::vector<Camera> cameras = RingCameras(8, 640, 480);
  const FrameTracker tracker(TrackerOptions{}, actor, cameras);
  const PoseParameterization& param = tracker.parameterization();
  const Pose truth = BuiltinOnActor(actor, "punch").frames[12];
  const FrameObservation o = ColourObservation(actor, cameras, truth, 3.0);
  const SurfaceColours colours = ObserveSurfaceColours(tracker, o, truth, 0.15);
  std::vector<ColourSample> samples = VisibleSamples(tracker, truth, colours);
  ASSERT_GT(samples.size(), 100u);
  std::vector<const cv::Mat*> images;
  for (const cv::Mat& m : o.colour) images.push_back(&m);
  // The reference a little off, so that the residuals are not zero; a large Huber threshold keeps
  // every residual quadratic (Huber's kink has no derivative).
  for (size_t i = 0; i < samples.size(); ++i) samples[i].reference += Vec3f::Constant(0.02f * ((i % 5) - 2.0f));
  const TermContext context{&tracker.model(), &tracker.base(), &cameras};
  const ColourTerm term(context, images, samples, 1.0, 0.05, 1e6);
  std::vector<double> x = ParametersFromPose(param, truth);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  for (double& v : x) v += u(rng);
  const int np = param.num_parameters(), nr = term.num_residuals();
  std::vector<double> r(nr), jac(static_cast<size_t>(nr) * np);
  const double* params[] = {x.data()};
  double* jacs[] = {jac.data()};
  ASSERT_TRUE(term.Evaluate(params, r.data(), jacs));
  const double h = 1e-5;
  double worst = 0, scale = 0;
  for (int k = 0; k < np; k += 3) {
    std::vector<double> xp = x, xm = x, rp(nr), rm(nr);
    xp[k] += h;
    xm[k] -= h;
    const double* pp[] = {xp.data()};
    const double* pm[] = {xm.data()};
    term.Evaluate(pp, rp.data(), nullptr);
    term.Evaluate(pm, rm.data(), nullptr);
    // Bilinear sampling has kinks at pixel borders: compare the column as a whole.
    double diff = 0, norm = 0;
    for (int i = 0; i < nr; ++i) {
      const double numeric = (rp[i] - rm[i]) / (2 * h);
      diff += std::pow(numeric - jac[static_cast<size_t>(i) * np + k], 2);
      norm += numeric * numeric;
    }
    worst = std::max(worst, std::sqrt(diff));
    scale = std::max(scale, std::sqrt(norm));
  }
  std::printf("%zu samples: largest column error %.4g of column norms up to %.4g\n", samples.size(), worst, scale);
  ASSERT_GT(scale, 0);
  EXPECT_LT(worst, 0.02 * scale);
}

TEST_F(ColourTermTest, PrefersTheTrueForearmToAMovedOne) {
  FilmPunch();
  std::vector<const cv::Mat*> images;
  for (const cv::Mat& m : observation_.colour) images.push_back(&m);
  const TermContext context{&tracker_->model(), &tracker_->base(), &cameras_};
  // Each pose judged on the forearm's and hand's vertices it shows (as a fit's outer iteration
  // does, with the whole body).
  const std::vector<BodyPart> arm = {BodyPart::kRightForearm, BodyPart::kRightHand};
  auto colour_cost = [&](const std::vector<double>& x) {
    const ColourTerm term(context, images, VisibleSamples(*tracker_, PoseOf(x), model_, arm), 1.0, 0.05, 2.0);
    return Cost(term, x);
  };
  const double at_truth = colour_cost(ElbowBent(0));
  for (double bend : {-0.5, 0.5}) {
    const double cost = colour_cost(ElbowBent(bend));
    std::printf("forearm colour cost: true %.3f, elbow bent by %+.1f rad %.3f\n", at_truth, bend, cost);
    EXPECT_GT(cost, 2 * at_truth + 0.1) << "elbow bent by " << bend;
  }
}

}  // namespace
}  // namespace vbc
