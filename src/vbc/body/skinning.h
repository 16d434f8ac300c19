// Skin weights and linear blend skinning.
#pragma once

#include <array>
#include <vector>

#include "vbc/body/mesh.h"
#include "vbc/body/skeleton.h"

namespace vbc {

inline constexpr int kMaxInfluences = 4;  // as glTF JOINTS_0 / WEIGHTS_0

// Up to four (joint, weight) influences per vertex; unused slots have weight 0 and joint 0.
struct SkinWeights {
  std::vector<std::array<int, kMaxInfluences>> joints;
  std::vector<std::array<float, kMaxInfluences>> weights;

  int num_vertices() const { return static_cast<int>(joints.size()); }
  // Largest |sum of weights - 1| over vertices.
  double MaxWeightSumError() const;
  // The joint with the largest weight at each vertex.
  std::vector<int> DominantJoints() const;
};

// Keeps the kMaxInfluences largest of `dense` (num_joints weights of one vertex), renormalized to
// sum 1; weights below `min_weight` are dropped first. All-zero input gets `fallback_joint`.
void SetInfluencesFromDense(const double* dense, int num_joints, int fallback_joint,
                            double min_weight, std::array<int, kMaxInfluences>* joints,
                            std::array<float, kMaxInfluences>* weights);

// Renormalizes every vertex's weights to sum 1 (imported assets, FBX especially, often do not).
// Vertices with no weight get joint `fallback_joint` with weight 1. Returns how many vertices
// needed renormalizing by more than 1e-6.
int RenormalizeWeights(SkinWeights* weights, int fallback_joint = 0);

// Linear blend skinning of positions and normals, parallel over vertices.
// `transforms` from SkinningTransforms(). Outputs are resized.
void SkinMesh(const std::vector<Vec3f>& rest_positions, const std::vector<Vec3f>& rest_normals,
              const SkinWeights& weights, const std::vector<Affine3f>& transforms,
              std::vector<Vec3f>* positions, std::vector<Vec3f>* normals);

// Single-threaded plain reference implementation of SkinMesh for tests.
void SkinMeshReference(const std::vector<Vec3f>& rest_positions,
                       const std::vector<Vec3f>& rest_normals, const SkinWeights& weights,
                       const std::vector<Affine3f>& transforms, std::vector<Vec3f>* positions,
                       std::vector<Vec3f>* normals);

}  // namespace vbc
