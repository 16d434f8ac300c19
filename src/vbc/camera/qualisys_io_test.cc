#include "vbc/camera/qualisys_io.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <fstream>

#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {
namespace fs = std::filesystem;

fs::path DemoCalibration() {
  return testing::SharedDataDir() / "multiview/pose2sim-demo/Demo_SinglePerson/calibration/Calib.qca.txt";
}

// Linear (DLT) triangulation from undistorted-normalized observations.
Vec3d TriangulateDlt(const std::vector<Camera>& cameras, const std::vector<Vec2d>& pixels) {
  Eigen::MatrixXd A(2 * cameras.size(), 4);
  for (size_t i = 0; i < cameras.size(); ++i) {
    const Vec3d ray = cameras[i].cam_from_world.linear() * cameras[i].UnprojectDirection(pixels[i]);
    const Vec2d n = ray.head<2>() / ray.z();
    Eigen::Matrix<double, 3, 4> P;
    P.leftCols<3>() = cameras[i].cam_from_world.linear();
    P.col(3) = cameras[i].cam_from_world.translation();
    A.row(2 * i) = n.x() * P.row(2) - P.row(0);
    A.row(2 * i + 1) = n.y() * P.row(2) - P.row(1);
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d X = svd.matrixV().col(3);
  return X.head<3>() / X(3);
}

TEST(Qualisys, ReadsPose2SimDemoConsistently) {
  VBC_REQUIRE_FILE(DemoCalibration());
  const std::vector<Camera> cameras = ReadQualisysCalibration(DemoCalibration());
  ASSERT_EQ(cameras.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(cameras[i].name, "cam0" + std::to_string(i + 1));
    EXPECT_EQ(cameras[i].width, 1088);
    EXPECT_EQ(cameras[i].height, 1920);
    EXPECT_NEAR(cameras[i].fx, 1681, 20);
    EXPECT_NEAR(cameras[i].cx, 544, 60);
    EXPECT_NEAR(cameras[i].cy, 960, 30);
  }
  // Least-squares point closest to all optical axes.
  Mat3d A = Mat3d::Zero();
  Vec3d b = Vec3d::Zero();
  for (const Camera& c : cameras) {
    const Vec3d d = c.ForwardInWorld().normalized();
    const Mat3d P = Mat3d::Identity() - d * d.transpose();
    A += P;
    b += P * c.CenterInWorld();
  }
  const Vec3d center = A.ldlt().solve(b);
  for (const Camera& c : cameras) {
    const Vec3d d = c.ForwardInWorld().normalized();
    const Vec3d v = center - c.CenterInWorld();
    EXPECT_GT(d.dot(v), 0.5) << c.name;  // in front
    EXPECT_LT((v - d.dot(v) * d).norm(), 1.5) << c.name;
    Vec2d pixel;
    double depth = 0;
    ASSERT_TRUE(c.Project(center, &pixel, &depth)) << c.name;
    EXPECT_GT(depth, 0);
    EXPECT_GE(pixel.x(), 0);
    EXPECT_LT(pixel.x(), c.width);
    EXPECT_GE(pixel.y(), 0);
    EXPECT_LT(pixel.y(), c.height);
    // World +z (QTM's up) is up in the portrait images: the person stands upright in the videos.
    Vec2d above;
    ASSERT_TRUE(c.Project(center + Vec3d(0, 0, 0.5), &above)) << c.name;
    EXPECT_LT(above.y(), pixel.y() - 100) << c.name;
    EXPECT_LT(std::abs(above.x() - pixel.x()), 0.5 * std::abs(above.y() - pixel.y())) << c.name;
    std::cout << c.name << " centre " << pixel.transpose() << " above " << above.transpose() << "\n";
  }
  // Round trip: a point near the convergence point, projected into all views, triangulated
  // back (DLT on undistorted rays) and reprojected.
  const Vec3d point = center + Vec3d(0.2, -0.1, 0.3);
  std::vector<Vec2d> pixels;
  for (const Camera& c : cameras) {
    Vec2d pixel;
    ASSERT_TRUE(c.Project(point, &pixel));
    pixels.push_back(pixel);
  }
  const Vec3d triangulated = TriangulateDlt(cameras, pixels);
  for (size_t i = 0; i < cameras.size(); ++i) {
    Vec2d pixel;
    ASSERT_TRUE(cameras[i].Project(triangulated, &pixel));
    EXPECT_LT((pixel - pixels[i]).norm(), 1e-6) << cameras[i].name;
  }
  std::cout << "convergence point " << center.transpose() << "\n";
}

TEST(Qualisys, MalformedFileIsInputError) {
  const fs::path dir = testing::TempDir("qualisys");
  const fs::path file = dir / "bad.qca.txt";
  {
    std::ofstream out(file);
    out << "<?xml version='1.0'?><calibration><cameras>"
           "<camera active=\"1\" serial=\"camX\" viewrotation=\"0\">"
           "<fov_video bottom=\"479\" left=\"0\" right=\"639\" top=\"0\"/>"
           "<transform r11=\"1\" r12=\"0\" r13=\"0\" r21=\"0\" r22=\"1\" r23=\"0\" r31=\"0\" "
           "r32=\"0\" r33=\"1\" x=\"0\" y=\"0\"/>"
           "<intrinsic centerPointU=\"20480\" centerPointV=\"15360\" focalLengthU=\"nan\" "
           "focalLengthV=\"32000\" radialDistortion1=\"0\" radialDistortion2=\"0\" "
           "radialDistortion3=\"0\" tangentalDistortion1=\"0\" tangentalDistortion2=\"0\"/>"
           "</camera></cameras></calibration>";
  }
  try {
    ReadQualisysCalibration(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.qca.txt"), std::string::npos) << what;
    EXPECT_NE(what.find("camX"), std::string::npos) << what;
  }
  EXPECT_THROW(ParseQualisysCalibration("<calibration></calibration>", "x"), InputError);
  EXPECT_THROW(ReadQualisysCalibration(dir / "absent.qca.txt"), InputError);
}

}  // namespace
}  // namespace vbc
