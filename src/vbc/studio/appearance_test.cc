#include "vbc/studio/appearance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "vbc/raster/rasterizer.h"
#include "vbc/studio/rig.h"
#include "vbc/studio/studio_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {
namespace {

using testing::BendJointToward;
using testing::CanonicalJointIndex;
using testing::MaybeWriteImage;

const CameraResponse kIdentityResponse;

Camera FrontCamera(int width = 640, int height = 480) {
  return LookAtCamera("front", Vec3d(0.3, 1.3, 3.2), Vec3d(0, 0.9, 0), Vec3d::UnitY(), 42, width, height);
}

// A close-up camera at `eye` aimed at a world point.
Camera CloseCamera(const Vec3d& eye, const Vec3d& target) {
  return LookAtCamera("close", eye, target, Vec3d::UnitY(), 30, 640, 480);
}

// Mean colour of a (2r+1)^2 patch around a pixel.
cv::Vec3d PatchMean(const cv::Mat& image, const Vec2d& pixel, int r = 1) {
  const int x = static_cast<int>(std::lround(pixel.x())), y = static_cast<int>(std::lround(pixel.y()));
  const cv::Rect rect = cv::Rect(x - r, y - r, 2 * r + 1, 2 * r + 1) & cv::Rect(0, 0, image.cols, image.rows);
  const cv::Scalar m = cv::mean(image(rect));
  return {m[0], m[1], m[2]};
}

// Vertices visible at their projected pixel: the rendered depth there is the vertex depth
// (within `tolerance_m`) and the 3x3 neighbourhood is inside the mask.
std::vector<int> VisibleVertices(const Actor& actor, const Pose& pose, const Camera& camera,
                                 const std::vector<int>& candidates, double tolerance_m = 0.01) {
  std::vector<Vec3f> positions, normals;
  PoseActorMesh(actor, pose, &positions, &normals);
  RasterOptions options;
  RasterBuffers buffers;
  Rasterize(options, camera, positions, actor.mesh.faces, {}, &buffers);
  std::vector<int> visible;
  for (int v : candidates) {
    Vec2d pixel;
    double depth;
    if (!camera.Project(positions[v].cast<double>(), &pixel, &depth)) continue;
    const int x = static_cast<int>(std::lround(pixel.x())), y = static_cast<int>(std::lround(pixel.y()));
    if (x < 2 || y < 2 || x >= camera.width - 2 || y >= camera.height - 2) continue;
    bool ok = true;
    for (int dy = -1; dy <= 1 && ok; ++dy) {
      for (int dx = -1; dx <= 1 && ok; ++dx) {
        ok = std::abs(buffers.depth[buffers.Index(x + dx, y + dy)] - depth) < tolerance_m;
      }
    }
    if (ok) visible.push_back(v);
  }
  return visible;
}

Vec2d ProjectVertex(const Actor& actor, const Pose& pose, const Camera& camera, int v) {
  std::vector<Vec3f> positions, normals;
  PoseActorMesh(actor, pose, &positions, &normals);
  Vec2d pixel;
  camera.Project(positions[v].cast<double>(), &pixel);
  return pixel;
}

StudioOptions NoNoise() {
  StudioOptions options;
  options.noise_sigma = 0;
  return options;
}

TEST(StudioOptions, CheckNamesTheField) {
  StudioOptions options;
  EXPECT_NO_THROW(options.Check());
  options.supersample = 9;
  try {
    options.Check();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("supersample = 9"), std::string::npos) << e.what();
  }
  options = StudioOptions();
  options.fold_min_bend_deg = 100;
  EXPECT_THROW(options.Check(), InputError);
  options = StudioOptions();
  options.key.direction_to_light = Vec3f::Zero();
  EXPECT_THROW(options.Check(), InputError);
}

TEST(CameraResponse, SeededSmallAndDifferentPerCamera) {
  const StudioOptions options;
  for (int c = 0; c < 12; ++c) {
    const CameraResponse r = MakeCameraResponse(options, c);
    const CameraResponse again = MakeCameraResponse(options, c);
    EXPECT_EQ(r.gain, again.gain);
    EXPECT_EQ(r.offset, again.offset);
    EXPECT_LE((r.gain - Vec3f::Ones()).cwiseAbs().maxCoeff(), 0.06f + 1e-6f);
    EXPECT_LE(r.offset.cwiseAbs().maxCoeff(), 4.0f / 255 + 1e-6f);
    if (c > 0) EXPECT_GT((r.gain - MakeCameraResponse(options, c - 1).gain).norm(), 1e-4f);
  }
  StudioOptions other = options;
  other.seed = 2;
  EXPECT_NE(MakeCameraResponse(other, 0).gain, MakeCameraResponse(options, 0).gain);
}

class StudioRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::StudioSampleActor() == nullptr)
      GTEST_SKIP() << "sample actor mesh absent: " << SampleActorOptions{}.mesh_file;
  }
  static const Actor& actor() { return *testing::StudioSampleActor(); }
  static Pose Rest() { return RestPose(actor().skeleton); }
  // Left elbow bent forward by `degrees`.
  static Pose ElbowBent(double degrees) {
    Pose pose = Rest();
    BendJointToward(actor(), CanonicalJoint::kLeftElbow, CanonicalJoint::kLeftWrist, Vec3d::UnitZ(), degrees, &pose);
    return pose;
  }
  // Left knee bent backward by `degrees`.
  static Pose KneeBent(double degrees) {
    Pose pose = Rest();
    BendJointToward(actor(), CanonicalJoint::kLeftKnee, CanonicalJoint::kLeftAnkle, -Vec3d::UnitZ(), degrees, &pose);
    return pose;
  }
  static Vec3d JointInWorld(const Pose& pose, CanonicalJoint joint) {
    return ForwardKinematics(actor().skeleton, pose)[CanonicalJointIndex(actor(), joint)].translation();
  }
};

TEST_F(StudioRenderTest, LooksLitShadowedAndPlausible) {
  // Not an assertion of looks: writes a few views under $VBC_STUDIO_IMAGES for a person to check,
  // and checks that the actor is lit (not black, not saturated) in every small8 camera.
  const StudioRenderer renderer(StudioOptions(), actor());
  Pose pose = Rest();
  BendJointToward(actor(), CanonicalJoint::kLeftElbow, CanonicalJoint::kLeftWrist, Vec3d::UnitZ(), 110, &pose);
  BendJointToward(actor(), CanonicalJoint::kRightShoulder, CanonicalJoint::kRightElbow, Vec3d::UnitY(), 80, &pose);
  BendJointToward(actor(), CanonicalJoint::kLeftHip, CanonicalJoint::kLeftKnee, Vec3d::UnitZ(), 60, &pose);
  BendJointToward(actor(), CanonicalJoint::kLeftKnee, CanonicalJoint::kLeftAnkle, -Vec3d::UnitZ(), 100, &pose);
  const std::vector<Camera> rig = MakeRig(RigPreset::kSmall8);
  for (size_t c = 0; c < rig.size(); ++c) {
    const StudioView view = renderer.Render(pose, rig[c], MakeCameraResponse(renderer.options(), c), c);
    MaybeWriteImage(rig[c].name + ".png", view.image);
    if (c == 0) MaybeWriteImage(rig[c].name + "_mask.png", view.mask);
    const cv::Scalar inside = cv::mean(view.image, view.mask);
    const double luma = (inside[0] + inside[1] + inside[2]) / 3;
    EXPECT_GT(luma, 40) << rig[c].name;
    EXPECT_LT(luma, 200) << rig[c].name;
    EXPECT_GT(cv::countNonZero(view.mask), 4000) << rig[c].name;
  }
  const Camera paper = MakeRig(RigPreset::kPaper12)[1];
  MaybeWriteImage("paper12_cam01.png", renderer.Render(pose, paper, MakeCameraResponse(renderer.options(), 1), 1).image);
  const Vec3d knee = JointInWorld(pose, CanonicalJoint::kLeftKnee);
  const Vec3d elbow = JointInWorld(pose, CanonicalJoint::kLeftElbow);
  MaybeWriteImage("knee_back.png", renderer.Render(pose, CloseCamera(knee + Vec3d(0.3, 0.2, -1.2), knee), kIdentityResponse, 0).image);
  MaybeWriteImage("elbow_front.png", renderer.Render(pose, CloseCamera(elbow + Vec3d(0.4, 0.1, 1.0), elbow), kIdentityResponse, 0).image);
}

// Sets the bone joint -> child to point along `direction` (world).
void AimBone(const Actor& actor, CanonicalJoint joint, CanonicalJoint child, const Vec3d& direction, Pose* pose) {
  const int j = CanonicalJointIndex(actor, joint), c = CanonicalJointIndex(actor, child);
  const std::vector<Rigid3d> world = ForwardKinematics(actor.skeleton, *pose);
  const Vec3d bone = world[c].translation() - world[j].translation();
  testing::RotateJointInWorld(actor.skeleton, j, Quatd::FromTwoVectors(bone, direction), pose);
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

TEST_F(StudioRenderTest, DeterministicForAnyThreadCount) {
  const StudioRenderer renderer(StudioOptions(), actor());
  const Pose pose = KneeBent(70);
  const Camera camera = FrontCamera();
  const CameraResponse response = MakeCameraResponse(renderer.options(), 3);
  const StudioView a = renderer.Render(pose, camera, response, 42);
  const StudioView b = renderer.Render(pose, camera, response, 42);
  StudioView c;
  {
    ThreadLimit one(1);
    c = renderer.Render(pose, camera, response, 42);
  }
  EXPECT_EQ(MaxAbsDiff(a.image, b.image), 0);
  EXPECT_EQ(MaxAbsDiff(a.image, c.image), 0);
  EXPECT_EQ(MaxAbsDiff(a.mask, c.mask), 0);
  EXPECT_EQ(MaxAbsDiff(a.coverage, c.coverage), 0);
  // A second renderer with the same options renders the same.
  const StudioRenderer other(StudioOptions(), actor());
  EXPECT_EQ(MaxAbsDiff(a.image, other.Render(pose, camera, response, 42).image), 0);
}

TEST_F(StudioRenderTest, NoiseKeyChangesOnlyTheNoise) {
  const StudioRenderer renderer(StudioOptions(), actor());
  const Pose pose = ElbowBent(60);
  const Camera camera = FrontCamera();
  const StudioView a = renderer.Render(pose, camera, kIdentityResponse, 1);
  const StudioView b = renderer.Render(pose, camera, kIdentityResponse, 2);
  EXPECT_EQ(MaxAbsDiff(a.mask, b.mask), 0);
  EXPECT_EQ(MaxAbsDiff(a.coverage, b.coverage), 0);
  cv::Mat da, db, diff;
  a.image.convertTo(da, CV_32FC3);
  b.image.convertTo(db, CV_32FC3);
  diff = da - db;
  cv::Scalar mean, stddev;
  cv::meanStdDev(diff.reshape(1), mean, stddev);
  const double sigma = renderer.options().noise_sigma;
  EXPECT_LT(std::abs(mean[0]), 0.05);
  // The difference of two independent noises: sqrt(2) sigma (quantization adds ~0.3).
  EXPECT_NEAR(stddev[0], std::sqrt(2.0) * sigma, 0.35);
  EXPECT_LE(MaxAbsDiff(a.image, b.image), 2 * 3.7 * sigma + 1.5);  // quantiles span +-3.7 sigma
}

TEST_F(StudioRenderTest, MaskIsHalfCoverageAndMatchesRasterization) {
  const StudioRenderer renderer(StudioOptions(), actor());
  const Pose pose = ElbowBent(90);
  // The paper's cameras (1296 x 972): at 640 x 480 the silhouette's border pixels, where one
  // sample at the pixel centre and half of 2 x 2 samples may disagree, weigh ~2 %.
  for (const Camera& camera : MakeRig(RigPreset::kPaper12)) {
    const StudioView view = renderer.Render(pose, camera, kIdentityResponse, 0);
    cv::Mat expected = view.coverage >= 128;
    EXPECT_EQ(MaxAbsDiff(view.mask, expected), 0) << camera.name;
    // Against a plain one-sample rasterization of the same pose.
    std::vector<Vec3f> positions, normals;
    PoseActorMesh(actor(), pose, &positions, &normals);
    RasterBuffers buffers;
    Rasterize(RasterOptions(), camera, positions, actor().mesh.faces, {}, &buffers);
    int both = 0, either = 0;
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const bool a = view.mask.at<uint8_t>(y, x) != 0, b = buffers.face_id[buffers.Index(x, y)] >= 0;
        both += a && b;
        either += a || b;
      }
    }
    ASSERT_GT(either, 0);
    EXPECT_GE(static_cast<double>(both) / either, 0.99) << camera.name;
  }
}

TEST_F(StudioRenderTest, HeadMaskIsTheMasksPixelsOfVisibleHeadFacets) {
  const StudioRenderer renderer(StudioOptions(), actor());
  const Pose pose = ElbowBent(90);
  std::vector<uint8_t> is_head(actor().mesh.num_faces(), 0);
  for (int f : actor().head_faces) is_head[f] = 1;
  std::vector<Vec3f> positions, normals;
  PoseActorMesh(actor(), pose, &positions, &normals);
  for (const Camera& camera : MakeRig(RigPreset::kSmall8)) {
    const StudioView view = renderer.Render(pose, camera, kIdentityResponse, 0);
    ASSERT_EQ(view.head_mask.type(), CV_8UC1);
    EXPECT_EQ(cv::countNonZero(view.head_mask & ~view.mask), 0) << camera.name;  // inside the mask
    // Against a one-sample rasterization: the pixels whose visible face is a head facet.
    RasterBuffers buffers;
    Rasterize(RasterOptions(), camera, positions, actor().mesh.faces, {}, &buffers);
    int both = 0, either = 0;
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const int f = buffers.face_id[buffers.Index(x, y)];
        const bool a = view.head_mask.at<uint8_t>(y, x) != 0, b = f >= 0 && is_head[f];
        both += a && b;
        either += a || b;
      }
    }
    ASSERT_GT(either, 100) << camera.name;  // the head is in view of every camera
    EXPECT_GE(static_cast<double>(both) / either, 0.9) << camera.name;
    // The head is the top of the silhouette.
    EXPECT_LT(cv::boundingRect(view.head_mask).y, cv::boundingRect(view.mask).y + 5) << camera.name;
  }
}

// THE point of the studio: a static texture cannot reproduce what the cameras see. The back of the
// thigh above the knee does not move when only the knee bends, yet its colour changes (folds and
// the crease), measurably beyond the noise; with folds, creases and shadows off it does not.
TEST_F(StudioRenderTest, SameSurfacePointChangesColourWithPose) {
  const Pose straight = Rest();
  const Pose bent = KneeBent(110);
  const Vec3d knee = JointInWorld(bent, CanonicalJoint::kLeftKnee);
  const Camera camera = CloseCamera(knee + Vec3d(0.5, 0.1, -1.0), knee);

  const StudioRenderer renderer(StudioOptions(), actor());
  std::vector<float> amplitude, crease;
  renderer.FoldAmplitudes(bent, &amplitude, &crease);
  // Thigh vertices with strong folds that the knee and the joints below it do not move.
  const int knee_joint = CanonicalJointIndex(actor(), CanonicalJoint::kLeftKnee);
  std::vector<bool> below_knee(actor().skeleton.num_joints(), false);
  for (int j = 0; j < actor().skeleton.num_joints(); ++j) {
    const int parent = actor().skeleton.parents[j];
    below_knee[j] = j == knee_joint || (parent >= 0 && below_knee[parent]);
  }
  std::vector<int> candidates;
  for (int v = 0; v < actor().mesh.num_vertices(); ++v) {
    if (actor().vertex_parts[v] != static_cast<uint8_t>(BodyPart::kLeftThigh) || amplitude[v] < 0.3f) continue;
    float moved = 0;
    for (int k = 0; k < kMaxInfluences; ++k)
      moved += below_knee[actor().weights.joints[v][k]] ? actor().weights.weights[v][k] : 0.f;
    if (moved < 0.1f) candidates.push_back(v);
  }
  std::vector<int> points;
  const std::vector<int> in_straight = VisibleVertices(actor(), straight, camera, candidates);
  for (int v : VisibleVertices(actor(), bent, camera, candidates)) {
    if (std::find(in_straight.begin(), in_straight.end(), v) != in_straight.end()) points.push_back(v);
  }
  ASSERT_GE(points.size(), 8u) << "too few thigh points near the knee visible in both poses";

  StudioOptions plain;
  plain.fold_strength = 0;
  plain.crease_darkening = 0;
  plain.key.casts_shadow = false;
  const StudioRenderer plain_renderer(plain, actor());
  auto changes = [&](const StudioRenderer& r) {
    const cv::Mat a = r.Render(straight, camera, kIdentityResponse, 11).image;
    const cv::Mat b = r.Render(bent, camera, kIdentityResponse, 12).image;
    std::vector<double> change;
    for (int v : points) {
      // The same surface point in both images (the knee moves it by a few pixels at most).
      const Vec2d pa = ProjectVertex(actor(), straight, camera, v), pb = ProjectVertex(actor(), bent, camera, v);
      EXPECT_LT((pa - pb).norm(), 12);
      const cv::Vec3d d = PatchMean(a, pa) - PatchMean(b, pb);
      change.push_back(std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}));
    }
    std::sort(change.begin(), change.end());
    return change[change.size() / 2];  // median over the points
  };
  const double noise = renderer.options().noise_sigma;  // per pixel; a 3x3 mean has sigma / 3
  const double with_folds = changes(renderer);
  const double without = changes(plain_renderer);
  EXPECT_GT(with_folds, 4 * noise) << "median colour change of " << points.size() << " points";
  EXPECT_GT(with_folds, 3 * without) << with_folds << " vs " << without;
  EXPECT_LT(without, 2 * noise);
  std::printf("median colour change over %zu points: %.2f levels with folds, %.2f without (noise %.1f)\n",
              points.size(), with_folds, without, noise);
}

TEST_F(StudioRenderTest, FoldsFollowTheBendAndStickToTheCloth) {
  const StudioRenderer renderer(StudioOptions(), actor());
  std::vector<float> amplitude, crease;
  renderer.FoldAmplitudes(Rest(), &amplitude, &crease);
  // Straight joints (the rest pose): no folds, no creases. (Shoulders are straight too: the rest
  // pose is their reference.)
  EXPECT_EQ(*std::max_element(amplitude.begin(), amplitude.end()), 0.f);
  EXPECT_EQ(*std::max_element(crease.begin(), crease.end()), 0.f);

  // The amplitude grows with the bend, only around the bent joint.
  double previous = 0;
  for (double degrees : {20.0, 45.0, 70.0, 100.0}) {
    renderer.FoldAmplitudes(ElbowBent(degrees), &amplitude, &crease);
    double sum = 0, elsewhere = 0;
    for (size_t v = 0; v < amplitude.size(); ++v) {
      const int site = renderer.folds().site()[v];
      (site >= 0 && renderer.folds().SiteName(site) == "left_elbow" ? sum : elsewhere) += amplitude[v];
    }
    EXPECT_GT(sum, previous) << degrees;
    EXPECT_EQ(elsewhere, 0) << degrees;
    previous = sum;
  }
  // The stripe phases are rest-pose coordinates: the same in every pose by construction; and the
  // same pose renders the same folds twice (see DeterministicForAnyThreadCount).
  // A small pose change changes the amplitudes a little (smooth in time).
  std::vector<float> a1, a2, c1, c2;
  renderer.FoldAmplitudes(ElbowBent(60), &a1, &c1);
  renderer.FoldAmplitudes(ElbowBent(61), &a2, &c2);
  float max_step = 0;
  for (size_t v = 0; v < a1.size(); ++v) max_step = std::max(max_step, std::abs(a1[v] - a2[v]));
  EXPECT_GT(max_step, 0.f);
  EXPECT_LT(max_step, 0.05f);
}

TEST_F(StudioRenderTest, RaisedArmShadowsTheTorso) {
  StudioOptions on = NoNoise();
  StudioOptions off = on;
  off.key.casts_shadow = false;
  const StudioRenderer with_shadows(on, actor());
  const StudioRenderer without_shadows(off, actor());
  const Camera camera = FrontCamera();
  // Darkened torso pixels (chest, abdomen) with shadows on vs off.
  auto darkened_torso = [&](const Pose& pose, cv::Mat* on_image, cv::Mat* off_image) {
    *on_image = with_shadows.Render(pose, camera, kIdentityResponse, 0).image;
    *off_image = without_shadows.Render(pose, camera, kIdentityResponse, 0).image;
    std::vector<Vec3f> positions, normals;
    PoseActorMesh(actor(), pose, &positions, &normals);
    RasterBuffers buffers;
    Rasterize(RasterOptions(), camera, positions, actor().mesh.faces, actor().face_parts, &buffers);
    int count = 0;
    for (int y = 0; y < camera.height; ++y) {
      for (int x = 0; x < camera.width; ++x) {
        const uint8_t part = buffers.labels[buffers.Index(x, y)];
        if (part != static_cast<uint8_t>(BodyPart::kChest) && part != static_cast<uint8_t>(BodyPart::kAbdomen)) continue;
        const cv::Vec3b a = on_image->at<cv::Vec3b>(y, x), b = off_image->at<cv::Vec3b>(y, x);
        const int drop = (b[0] + b[1] + b[2]) - (a[0] + a[1] + a[2]);
        count += drop > 30;
      }
    }
    return count;
  };
  Pose raised = Rest();
  AimBone(actor(), CanonicalJoint::kLeftShoulder, CanonicalJoint::kLeftElbow, Vec3d(0.1, 0.05, 1), &raised);
  cv::Mat on_raised, off_raised, on_rest, off_rest;
  const int shadowed_raised = darkened_torso(raised, &on_raised, &off_raised);
  const int shadowed_rest = darkened_torso(Rest(), &on_rest, &off_rest);
  MaybeWriteImage("shadow_on.png", on_raised);
  MaybeWriteImage("shadow_off.png", off_raised);
  EXPECT_GT(shadowed_raised, shadowed_rest + 300) << shadowed_raised << " vs " << shadowed_rest;
  // Shadows only ever darken.
  cv::Mat brighter;
  cv::subtract(on_raised, off_raised, brighter);
  EXPECT_LE(cv::norm(brighter, cv::NORM_INF), 1);
}

TEST_F(StudioRenderTest, ColourResponseDiffersPerCamera) {
  const StudioRenderer renderer(NoNoise(), actor());
  const Camera camera = FrontCamera();
  const cv::Mat plain = renderer.Render(Rest(), camera, kIdentityResponse, 0).image;
  cv::Scalar previous;
  for (int c = 0; c < 4; ++c) {
    const CameraResponse response = MakeCameraResponse(renderer.options(), c);
    const cv::Mat image = renderer.Render(Rest(), camera, response, 0).image;
    const cv::Scalar mean = cv::mean(image);
    // Same scene, different colours: the means follow gain * plain + offset (BGR vs RGB order).
    const cv::Scalar base = cv::mean(plain);
    for (int ch = 0; ch < 3; ++ch) {
      const int rgb = 2 - ch;
      EXPECT_NEAR(mean[ch], response.gain[rgb] * base[ch] + 255 * response.offset[rgb], 1.0) << c << " " << ch;
    }
    if (c > 0) EXPECT_GT(cv::norm(mean - previous), 1.0) << c;
    previous = mean;
  }
}

}  // namespace
}  // namespace vbc
