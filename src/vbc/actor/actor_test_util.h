// Test helper: two actors are equal in every stored field (exact, textures pixel for pixel).
#pragma once

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"

namespace vbc::testing {

inline void ExpectSameActor(const Actor& a, const Actor& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.joint_convention, b.joint_convention);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.normals, b.mesh.normals);
  EXPECT_EQ(a.mesh.uvs, b.mesh.uvs);
  EXPECT_EQ(a.mesh.faces, b.mesh.faces);
  EXPECT_EQ(a.mesh.face_materials, b.mesh.face_materials);
  EXPECT_EQ(a.mesh.weld, b.mesh.weld);
  EXPECT_EQ(a.weights.joints, b.weights.joints);
  EXPECT_EQ(a.weights.weights, b.weights.weights);
  EXPECT_EQ(a.skeleton.joint_names, b.skeleton.joint_names);
  EXPECT_EQ(a.skeleton.parents, b.skeleton.parents);
  ASSERT_EQ(a.skeleton.num_joints(), b.skeleton.num_joints());
  for (int j = 0; j < a.skeleton.num_joints(); ++j) {
    EXPECT_EQ(a.skeleton.rest_offsets[j], b.skeleton.rest_offsets[j]) << a.skeleton.joint_names[j];
    EXPECT_EQ(a.skeleton.rest_rotations[j].coeffs(), b.skeleton.rest_rotations[j].coeffs())
        << a.skeleton.joint_names[j];
  }
  EXPECT_EQ(a.canonical_joints, b.canonical_joints);
  EXPECT_EQ(a.vertex_parts, b.vertex_parts);
  EXPECT_EQ(a.face_parts, b.face_parts);
  EXPECT_EQ(a.head_faces, b.head_faces);
  EXPECT_EQ(a.face_faces, b.face_faces);
  ASSERT_EQ(a.mesh.materials.size(), b.mesh.materials.size());
  for (size_t m = 0; m < a.mesh.materials.size(); ++m) {
    EXPECT_EQ(a.mesh.materials[m].name, b.mesh.materials[m].name);
    ASSERT_EQ(a.mesh.materials[m].texture.size(), b.mesh.materials[m].texture.size()) << m;
    if (a.mesh.materials[m].texture.empty()) continue;
    EXPECT_EQ(cv::norm(a.mesh.materials[m].texture, b.mesh.materials[m].texture, cv::NORM_INF), 0.0) << m;
  }
}

}  // namespace vbc::testing
