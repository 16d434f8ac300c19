#include "vbc/body/skinning.h"

#include <gtest/gtest.h>

#include <random>

namespace vbc {
namespace {

struct Fixture {
  Skeleton skeleton;
  SkinWeights weights;
  std::vector<Vec3f> positions, normals;
};

Fixture RandomFixture(int num_vertices, int num_joints, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  Fixture f;
  for (int j = 0; j < num_joints; ++j) {
    f.skeleton.joint_names.push_back("j" + std::to_string(j));
    f.skeleton.parents.push_back(j == 0 ? -1 : static_cast<int>(rng() % j));
    f.skeleton.rest_offsets.emplace_back(u(rng), u(rng), u(rng));
    f.skeleton.rest_rotations.push_back(Quatd(Eigen::AngleAxisd(u(rng), Vec3d(u(rng), u(rng), 1).normalized())));
  }
  std::vector<double> dense(num_joints);
  f.weights.joints.resize(num_vertices);
  f.weights.weights.resize(num_vertices);
  for (int v = 0; v < num_vertices; ++v) {
    f.positions.emplace_back(u(rng), u(rng), u(rng));
    f.normals.push_back(Vec3f(u(rng), u(rng), u(rng)).normalized());
    for (double& d : dense) d = std::max(0.f, u(rng));
    SetInfluencesFromDense(dense.data(), num_joints, 0, 0.0, &f.weights.joints[v], &f.weights.weights[v]);
  }
  return f;
}

TEST(Skinning, RestPoseIsIdentity) {
  const Fixture f = RandomFixture(500, 12, 1);
  std::vector<Vec3f> p, n;
  SkinMesh(f.positions, f.normals, f.weights, SkinningTransforms(f.skeleton, RestPose(f.skeleton)), &p, &n);
  for (size_t v = 0; v < p.size(); ++v) {
    EXPECT_LT((p[v] - f.positions[v]).norm(), 1e-5f);
    EXPECT_LT((n[v] - f.normals[v]).norm(), 1e-5f);
  }
}

TEST(Skinning, ParallelKernelMatchesReference) {
  const Fixture f = RandomFixture(5000, 20, 2);
  Pose pose = RestPose(f.skeleton);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (auto& r : pose.rotations) r = Quatd(Eigen::AngleAxisd(u(rng), Vec3d(u(rng), u(rng), u(rng)).normalized()));
  pose.root_translation = Vec3d(0.5, 0.2, -1);
  const auto transforms = SkinningTransforms(f.skeleton, pose);
  std::vector<Vec3f> p, n, pr, nr;
  SkinMesh(f.positions, f.normals, f.weights, transforms, &p, &n);
  SkinMeshReference(f.positions, f.normals, f.weights, transforms, &pr, &nr);
  for (size_t v = 0; v < p.size(); ++v) {
    EXPECT_LT((p[v] - pr[v]).norm(), 1e-4f);
    EXPECT_LT((n[v] - nr[v]).norm(), 1e-4f);
  }
}

TEST(Skinning, TopFourInfluencesRenormalized) {
  const double dense[6] = {0.1, 0.5, 0.0, 0.2, 0.15, 0.05};
  std::array<int, kMaxInfluences> j;
  std::array<float, kMaxInfluences> w;
  SetInfluencesFromDense(dense, 6, 0, 0.0, &j, &w);
  EXPECT_EQ(j[0], 1);
  EXPECT_EQ(j[1], 3);
  EXPECT_EQ(j[2], 4);
  EXPECT_EQ(j[3], 0);
  EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-6);
  EXPECT_NEAR(w[0], 0.5 / 0.95, 1e-6);
}

TEST(Skinning, RenormalizeFixesSumsAndEmptyVertices) {
  SkinWeights sw;
  sw.joints = {{1, 2, 0, 0}, {0, 0, 0, 0}};
  sw.weights = {{0.3f, 0.3f, 0.f, 0.f}, {0.f, 0.f, 0.f, 0.f}};
  EXPECT_EQ(RenormalizeWeights(&sw, 5), 2);
  EXPECT_LT(sw.MaxWeightSumError(), 1e-6);
  EXPECT_EQ(sw.joints[1][0], 5);
}

}  // namespace
}  // namespace vbc
