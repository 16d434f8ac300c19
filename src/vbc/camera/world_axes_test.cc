#include "vbc/camera/world_axes.h"

#include <gtest/gtest.h>

#include "vbc/camera/calibration_io.h"
#include "vbc/camera/qualisys_io.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

// A ring of upright cameras around the origin of a world whose up is `up` (built Y-up, then
// turned so that +Y goes to `up`).
std::vector<Camera> RingWithUp(const Vec3d& up) {
  std::vector<Camera> cameras;
  for (int c = 0; c < 5; ++c) {
    const double a = 2 * M_PI * c / 5;
    cameras.push_back(LookAtCamera("c" + std::to_string(c), Vec3d(3 * std::sin(a), 1.5, 3 * std::cos(a)),
                                   Vec3d(0, 1, 0), Vec3d::UnitY(), 50, 320, 240));
  }
  RotateWorld(Quatd::FromTwoVectors(Vec3d::UnitY(), up).toRotationMatrix(), &cameras);
  return cameras;
}

TEST(WorldAxes, DetectsTheUpAxisTheCamerasAgreeOn) {
  for (const std::string name : {"+x", "-x", "+y", "-y", "+z", "-z"}) {
    const UpAxisEstimate e = DetectUpAxis(RingWithUp(AxisFromName(name, "test")));
    EXPECT_EQ(e.axis, name);
    EXPECT_GT(e.agreement, 0.9);
  }
}

TEST(WorldAxes, TurningUpOntoYKeepsEveryProjection) {
  const Vec3d up = Vec3d(0.1, -0.3, 0.9).normalized();
  std::vector<Camera> cameras = RingWithUp(up);
  const std::vector<Camera> before = cameras;
  const Mat3d r = YUpFromWorld(up);
  EXPECT_LT((r * up - Vec3d::UnitY()).norm(), 1e-12);
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
  RotateWorld(r, &cameras);
  EXPECT_EQ(DetectUpAxis(cameras).axis, "+y");
  const Vec3d point = Quatd::FromTwoVectors(Vec3d::UnitY(), up) * Vec3d(0.2, 1.1, -0.1);
  for (size_t c = 0; c < cameras.size(); ++c) {
    Vec2d a, b;
    ASSERT_TRUE(before[c].Project(point, &a));
    ASSERT_TRUE(cameras[c].Project(r * point, &b));
    EXPECT_LT((a - b).norm(), 1e-9);
  }
  // Straight down: a half turn.
  EXPECT_LT((YUpFromWorld(-Vec3d::UnitY()) * -Vec3d::UnitY() - Vec3d::UnitY()).norm(), 1e-12);
}

TEST(WorldAxes, Pose2SimDemoIsZUp) {
  const auto path = testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson/calibration/Calib.qca.txt";
  VBC_REQUIRE_FILE(path);
  const UpAxisEstimate e = DetectUpAxis(ReadQualisysCalibration(path));
  EXPECT_EQ(e.axis, "+z");
  EXPECT_GT(e.agreement, 0.8);
}

TEST(WorldAxes, BadAxisNamesAreInputErrors) {
  EXPECT_THROW(AxisFromName("z", "--world-up"), InputError);
  EXPECT_THROW(AxisFromName("+w", "--world-up"), InputError);
  try {
    AxisFromName("up", "--world-up");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--world-up"), std::string::npos);
  }
  EXPECT_THROW(DetectUpAxis({}), InputError);
}

}  // namespace
}  // namespace vbc
