#include "vbc/body/skinning.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

double SkinWeights::MaxWeightSumError() const {
  double worst = 0;
  for (const auto& w : weights) {
    double sum = 0;
    for (float x : w) sum += x;
    worst = std::max(worst, std::abs(sum - 1.0));
  }
  return worst;
}

std::vector<int> SkinWeights::DominantJoints() const {
  std::vector<int> dominant(joints.size());
  for (size_t v = 0; v < joints.size(); ++v) {
    int best = 0;
    for (int k = 1; k < kMaxInfluences; ++k) {
      if (weights[v][k] > weights[v][best]) best = k;
    }
    dominant[v] = joints[v][best];
  }
  return dominant;
}

void SetInfluencesFromDense(const double* dense, int num_joints, int fallback_joint,
                            double min_weight, std::array<int, kMaxInfluences>* joints,
                            std::array<float, kMaxInfluences>* weights) {
  std::array<int, kMaxInfluences> best_j{};
  std::array<double, kMaxInfluences> best_w{};
  best_j.fill(0);
  best_w.fill(0.0);
  for (int j = 0; j < num_joints; ++j) {
    const double w = dense[j];
    if (!(w > min_weight)) continue;
    // Insertion into a descending top-k list.
    int k = kMaxInfluences - 1;
    if (w <= best_w[k]) continue;
    while (k > 0 && best_w[k - 1] < w) {
      best_w[k] = best_w[k - 1];
      best_j[k] = best_j[k - 1];
      --k;
    }
    best_w[k] = w;
    best_j[k] = j;
  }
  const double sum = std::accumulate(best_w.begin(), best_w.end(), 0.0);
  for (int k = 0; k < kMaxInfluences; ++k) {
    (*joints)[k] = best_j[k];
    (*weights)[k] = sum > 0 ? static_cast<float>(best_w[k] / sum) : 0.f;
  }
  if (!(sum > 0)) {
    (*joints)[0] = fallback_joint;
    (*weights)[0] = 1.f;
  }
}

int RenormalizeWeights(SkinWeights* weights, int fallback_joint) {
  int changed = 0;
  for (size_t v = 0; v < weights->joints.size(); ++v) {
    auto& w = weights->weights[v];
    double sum = 0;
    for (float& x : w) {
      if (!(x > 0)) x = 0;  // negatives and NaNs out
      sum += x;
    }
    if (std::abs(sum - 1.0) > 1e-6) ++changed;
    if (sum > 0) {
      for (float& x : w) x = static_cast<float>(x / sum);
    } else {
      weights->joints[v] = {fallback_joint, 0, 0, 0};
      w = {1.f, 0.f, 0.f, 0.f};
    }
  }
  return changed;
}

namespace {

template <bool kWithNormals>
void SkinRange(int64_t begin, int64_t end, const Vec3f* rest_positions, const Vec3f* rest_normals,
               const std::array<int, kMaxInfluences>* joints,
               const std::array<float, kMaxInfluences>* weights, const Affine3f* transforms,
               Vec3f* positions, Vec3f* normals) {
  static_assert(kMaxInfluences == 4);
  for (int64_t v = begin; v < end; ++v) {
    const std::array<int, kMaxInfluences>& j = joints[v];
    const std::array<float, kMaxInfluences>& w = weights[v];
    // Blend the matrices first, then apply once (cheaper than blending four points). The full
    // column-major 4x4 matrices are blended: four SIMD columns each (their top-3-row block is
    // strided and would be blended one float at a time). Unused slots have weight 0 and a valid
    // joint, so all four are blended without a branch.
    const Eigen::Matrix4f m = w[0] * transforms[j[0]].matrix() + w[1] * transforms[j[1]].matrix() +
                              w[2] * transforms[j[2]].matrix() + w[3] * transforms[j[3]].matrix();
    const Vec3f& p = rest_positions[v];
    const Eigen::Vector4f moved = m.col(0) * p.x() + m.col(1) * p.y() + m.col(2) * p.z() + m.col(3);
    positions[v] = moved.head<3>();
    if constexpr (kWithNormals) {
      // The blended linear part; LBS matrices are near-rotations, so no inverse-transpose.
      const Vec3f& n = rest_normals[v];
      const Eigen::Vector4f turned = m.col(0) * n.x() + m.col(1) * n.y() + m.col(2) * n.z();
      const float length2 = turned.head<3>().squaredNorm();
      normals[v] = length2 > 0 ? Vec3f(turned.head<3>() * (1.f / std::sqrt(length2))) : n;
    }
  }
}

}  // namespace

void SkinMesh(const std::vector<Vec3f>& rest_positions, const std::vector<Vec3f>& rest_normals,
              const SkinWeights& weights, const std::vector<Affine3f>& transforms,
              std::vector<Vec3f>* positions, std::vector<Vec3f>* normals) {
  const int64_t n = static_cast<int64_t>(rest_positions.size());
  VBC_CHECK_EQ(weights.num_vertices(), static_cast<int>(n));
  const bool with_normals = normals != nullptr && rest_normals.size() == rest_positions.size();
  positions->resize(n);
  if (with_normals) normals->resize(n);
  ParallelForRange(n, 2048, [&](int64_t begin, int64_t end) {
    if (with_normals) {
      SkinRange<true>(begin, end, rest_positions.data(), rest_normals.data(), weights.joints.data(),
                      weights.weights.data(), transforms.data(), positions->data(), normals->data());
    } else {
      SkinRange<false>(begin, end, rest_positions.data(), nullptr, weights.joints.data(),
                       weights.weights.data(), transforms.data(), positions->data(), nullptr);
    }
  });
}

void SkinMeshReference(const std::vector<Vec3f>& rest_positions,
                       const std::vector<Vec3f>& rest_normals, const SkinWeights& weights,
                       const std::vector<Affine3f>& transforms, std::vector<Vec3f>* positions,
                       std::vector<Vec3f>* normals) {
  const size_t n = rest_positions.size();
  positions->assign(n, Vec3f::Zero());
  normals->assign(n, Vec3f::Zero());
  for (size_t v = 0; v < n; ++v) {
    Vec3f nn = Vec3f::Zero();
    for (int k = 0; k < kMaxInfluences; ++k) {
      const Affine3f& t = transforms[weights.joints[v][k]];
      (*positions)[v] += weights.weights[v][k] * (t * rest_positions[v]);
      nn += weights.weights[v][k] * (t.linear() * rest_normals[v]);
    }
    (*normals)[v] = nn.normalized();
  }
}

}  // namespace vbc
