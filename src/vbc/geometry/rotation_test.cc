#include "vbc/geometry/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace vbc {
namespace {

TEST(Rotation, EulerOrderIsIntrinsicLeftToRight) {
  const Quatd q = QuatFromEulerDegrees("ZXY", Vec3d(90, 0, 0));
  EXPECT_TRUE((q * Vec3d::UnitX()).isApprox(Vec3d::UnitY(), 1e-12));
  // Rz(90) * Rx(90): x-axis maps through Rx (unchanged) then Rz -> +Y.
  const Quatd r = QuatFromEulerDegrees("ZXY", Vec3d(90, 90, 0));
  EXPECT_TRUE((r * Vec3d::UnitY()).isApprox(Quatd(Eigen::AngleAxisd(M_PI / 2, Vec3d::UnitZ())) *
                                                Vec3d::UnitZ(), 1e-12));
}

TEST(Rotation, BestRotationRecoversRandomRotation) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  const Quatd truth = Quatd(Eigen::AngleAxisd(1.2, Vec3d(1, 2, 3).normalized()));
  std::vector<Vec3d> from, to;
  for (int i = 0; i < 5; ++i) {
    from.emplace_back(n(rng), n(rng), n(rng));
    to.push_back(truth * from.back());
  }
  EXPECT_LT(RotationAngle(BestRotation(from, to) * truth.inverse()), 1e-9);
}

TEST(Rotation, SlerpTakesShortArc) {
  const Quatd a = Quatd::Identity();
  Quatd b(Eigen::AngleAxisd(0.5, Vec3d::UnitY()));
  b.coeffs() = -b.coeffs();  // same rotation, opposite hemisphere
  EXPECT_NEAR(RotationAngle(Slerp(a, b, 0.5)), 0.25, 1e-12);
}

}  // namespace
}  // namespace vbc
