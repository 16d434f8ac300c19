#include "vbc/camera/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <random>

#include "vbc/util/exception.h"

namespace vbc {
namespace {

// A camera with realistic distortion looking roughly at the origin from (0.3, 1.2, 4).
Camera DistortedCamera() {
  Camera camera =
      LookAtCamera("c0", Vec3d(0.3, 1.2, 4.0), Vec3d(0, 1, 0), Vec3d::UnitY(), 50, 640, 480);
  camera.fx = 520.0;
  camera.fy = 515.0;
  camera.cx = 321.3;
  camera.cy = 238.7;
  camera.dist = {-0.21, 0.07, 0.0012, -0.0008, -0.011};
  return camera;
}

TEST(CameraTest, ProjectMatchesOpenCvProjectPoints) {
  const Camera camera = DistortedCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<cv::Point3d> points;
  for (int i = 0; i < 200; ++i)
    points.emplace_back(uniform(rng), 1.0 + uniform(rng), 0.5 * uniform(rng));

  const Mat3d r = camera.cam_from_world.linear();
  cv::Mat rot(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot.at<double>(i, j) = r(i, j);
  cv::Mat rvec;
  cv::Rodrigues(rot, rvec);
  const Vec3d t = camera.cam_from_world.translation();
  const cv::Mat tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
  const cv::Mat k =
      (cv::Mat_<double>(3, 3) << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Mat dist(1, 5, CV_64F, const_cast<double*>(camera.dist.data()));
  std::vector<cv::Point2d> expected;
  cv::projectPoints(points, rvec, tvec, k, dist, expected);

  for (size_t i = 0; i < points.size(); ++i) {
    Vec2d pixel;
    ASSERT_TRUE(camera.Project(Vec3d(points[i].x, points[i].y, points[i].z), &pixel));
    EXPECT_NEAR(pixel.x(), expected[i].x, 1e-6) << "point " << i;
    EXPECT_NEAR(pixel.y(), expected[i].y, 1e-6) << "point " << i;
  }
}

TEST(CameraTest, UnprojectInvertsProject) {
  const Camera camera = DistortedCamera();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-0.8, 0.8);
  for (int i = 0; i < 100; ++i) {
    const Vec3d point(uniform(rng), 1.0 + uniform(rng), uniform(rng));
    Vec2d pixel;
    double depth = 0;
    ASSERT_TRUE(camera.Project(point, &pixel, &depth));
    EXPECT_LT((camera.Unproject(pixel, depth) - point).norm(), 1e-8) << "point " << i;
    const Vec3d ray = camera.UnprojectDirection(pixel);
    EXPECT_NEAR(ray.dot((point - camera.CenterInWorld()).normalized()), 1.0, 1e-12);
  }
}

TEST(CameraTest, ProjectRejectsPointsBehind) {
  const Camera camera = DistortedCamera();
  Vec2d pixel;
  double depth = 0;
  const Vec3d behind = camera.CenterInWorld() - camera.ForwardInWorld();
  EXPECT_FALSE(camera.Project(behind, &pixel, &depth));
  EXPECT_NEAR(depth, -1.0, 1e-12);
}

TEST(CameraTest, LookAtPutsTargetAtPrincipalPointAndUpIsUp) {
  const Vec3d eye(2.0, 1.7, 3.0), target(0.1, 0.9, -0.2);
  const Camera camera = LookAtCamera("look", eye, target, Vec3d::UnitY(), 45, 800, 600);
  EXPECT_NO_THROW(camera.Check("test"));
  Vec2d pixel;
  double depth = 0;
  ASSERT_TRUE(camera.Project(target, &pixel, &depth));
  EXPECT_NEAR(pixel.x(), camera.cx, 1e-9);
  EXPECT_NEAR(pixel.y(), camera.cy, 1e-9);
  EXPECT_NEAR(depth, (target - eye).norm(), 1e-12);
  EXPECT_NEAR(camera.cx, 399.5, 1e-12);
  EXPECT_NEAR(camera.cy, 299.5, 1e-12);
  EXPECT_NEAR(VerticalFovDeg(camera), 45, 1e-9);
  EXPECT_LT((camera.CenterInWorld() - eye).norm(), 1e-12);

  // A point above the target is higher in the image (smaller v) and at the same u.
  Vec2d above;
  ASSERT_TRUE(camera.Project(target + Vec3d(0, 0.2, 0), &above));
  EXPECT_LT(above.y(), pixel.y() - 1.0);
  EXPECT_NEAR(above.x(), pixel.x(), 1e-9);

  // Seen from +Z looking at the origin, world +X is to the right in the image.
  const Camera front =
      LookAtCamera("front", Vec3d(0, 0, 5), Vec3d::Zero(), Vec3d::UnitY(), 40, 100, 100);
  Vec2d right;
  ASSERT_TRUE(front.Project(Vec3d(0.5, 0, 0), &right));
  EXPECT_GT(right.x(), front.cx + 1.0);
}

TEST(CameraTest, ScaleCameraImageKeepsTheFieldOfViewAndTheImageCentre) {
  Camera cam = LookAtCamera("c", Vec3d(0, 1, 4), Vec3d(0, 1, 0), Vec3d(0, 1, 0), 40, 1296, 972);
  const Vec3d point(0.3, 1.4, 0.2);
  Vec2d before, after;
  ASSERT_TRUE(cam.Project(point, &before));
  ScaleCameraImage(648, 486, &cam);
  EXPECT_EQ(cam.width, 648);
  EXPECT_EQ(cam.height, 486);
  EXPECT_NEAR(VerticalFovDeg(cam), 40, 1e-9);
  EXPECT_NEAR(cam.cx, 0.5 * (648 - 1), 1e-12);
  ASSERT_TRUE(cam.Project(point, &after));
  // Same point of the image plane: pixel edges scale, so (x + 0.5) halves.
  EXPECT_NEAR(after.x() + 0.5, 0.5 * (before.x() + 0.5), 1e-9);
  EXPECT_NEAR(after.y() + 0.5, 0.5 * (before.y() + 0.5), 1e-9);
}

TEST(CameraTest, LookAtStraightDownIsStillARotation) {
  const Camera camera =
      LookAtCamera("down", Vec3d(0, 5, 0), Vec3d::Zero(), Vec3d::UnitY(), 40, 64, 48);
  EXPECT_NO_THROW(camera.Check("test"));
  Vec2d pixel;
  ASSERT_TRUE(camera.Project(Vec3d::Zero(), &pixel));
  EXPECT_NEAR(pixel.x(), camera.cx, 1e-9);
  EXPECT_NEAR(pixel.y(), camera.cy, 1e-9);
}

TEST(CameraTest, CheckNamesTheBadField) {
  Camera camera = DistortedCamera();
  camera.cam_from_world.linear() *= 1.1;  // scaled: not a rotation
  try {
    camera.Check("rig.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'c0'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rotation"), std::string::npos) << e.what();
  }
  camera = DistortedCamera();
  camera.fy = 0;
  EXPECT_THROW(camera.Check("rig.json"), InputError);
}

}  // namespace
}  // namespace vbc
