#include "vbc/actor/actor_import.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

fs::path SharedActor() { return testing::SharedDataDir() / "actors/mh-male-casual/actor.glb"; }

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ActorImport, SharedRiggedTexturedGltf) {
  VBC_REQUIRE_FILE(SharedActor());
  const Actor actor = ImportRiggedActor({}, SharedActor());
  EXPECT_EQ(actor.skeleton.num_joints(), 31);
  EXPECT_EQ(actor.joint_convention, "cmu_mb");
  EXPECT_GE(actor.mesh.num_vertices(), 13000);
  EXPECT_EQ(actor.mesh.materials.size(), 4u);
  for (const Material& m : actor.mesh.materials) EXPECT_FALSE(m.texture.empty()) << m.name;
  EXPECT_LT(actor.weights.MaxWeightSumError(), 1e-5);
  const AlignedBox3 box = BoundingBox(actor.mesh.positions);
  EXPECT_NEAR(box.min.y(), 0.0, 0.01);
  EXPECT_NEAR(box.max.y(), 1.75, 0.02);
  // Rest joint positions agree with the asset's documentation: Hips at y = 0.9407.
  const std::vector<Rigid3d> rest = RestWorldFromJoint(actor.skeleton);
  EXPECT_NEAR(rest[actor.skeleton.FindJoint("Hips")].translation().y(), 0.9407, 1e-3);
  EXPECT_GT(actor.face_faces.size(), 50u);
}

TEST(ActorGltf, SaveLoadRoundTripsExactly) {
  VBC_REQUIRE_FILE(SharedActor());
  const Actor a = ImportRiggedActor({}, SharedActor());
  const fs::path path = testing::TempDir("actor_gltf") / "roundtrip.glb";
  SaveActorGlb(a, path);
  ASSERT_TRUE(IsVbcActorFile(path));
  const Actor b = LoadActorGlb(path);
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
  for (int j = 0; j < a.skeleton.num_joints(); ++j) {
    EXPECT_EQ(a.skeleton.rest_offsets[j], b.skeleton.rest_offsets[j]);
    EXPECT_EQ(a.skeleton.rest_rotations[j].coeffs(), b.skeleton.rest_rotations[j].coeffs());
  }
  EXPECT_EQ(a.canonical_joints, b.canonical_joints);
  EXPECT_EQ(a.vertex_parts, b.vertex_parts);
  EXPECT_EQ(a.face_parts, b.face_parts);
  EXPECT_EQ(a.head_faces, b.head_faces);
  EXPECT_EQ(a.face_faces, b.face_faces);
  ASSERT_EQ(a.mesh.materials.size(), b.mesh.materials.size());
  for (size_t m = 0; m < a.mesh.materials.size(); ++m) {
    EXPECT_EQ(cv::norm(a.mesh.materials[m].texture, b.mesh.materials[m].texture, cv::NORM_INF), 0.0) << m;
  }
}

TEST(ActorImport, MeshWithoutUvsIsAnError) {
  const fs::path dir = testing::TempDir("actor_bad");
  WriteText(dir / "no_uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string m = ErrorOf([&] { ImportScene({}, dir / "no_uv.obj"); });
  EXPECT_NE(m.find("no_uv.obj"), std::string::npos) << m;
  EXPECT_NE(m.find("no texture coordinates"), std::string::npos) << m;
}

TEST(ActorImport, MissingTextureFileIsAnError) {
  const fs::path dir = testing::TempDir("actor_bad");
  WriteText(dir / "tex.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd missing_texture.png\n");
  WriteText(dir / "tex.obj", "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n");
  const std::string m = ErrorOf([&] { ImportScene({}, dir / "tex.obj"); });
  EXPECT_NE(m.find("missing_texture.png"), std::string::npos) << m;
  EXPECT_NE(m.find("missing"), std::string::npos) << m;
  // Not required: a warning, base colour kept.
  ActorImportOptions lenient;
  lenient.require_textures = false;
  EXPECT_NO_THROW(ImportScene(lenient, dir / "tex.obj"));
}

TEST(ActorImport, UnriggedMeshIsNotARiggedActor) {
  const fs::path dir = testing::TempDir("actor_bad");
  WriteText(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const std::string m = ErrorOf([&] { ImportRiggedActor({}, dir / "tri.obj"); });
  EXPECT_NE(m.find("no skeleton"), std::string::npos) << m;
  EXPECT_NE(ErrorOf([&] { ImportScene({}, dir / "absent.glb"); }).find("no such file"), std::string::npos);
  WriteText(dir / "garbage.glb", "this is not gltf");
  EXPECT_NE(ErrorOf([&] { LoadActor(dir / "garbage.glb"); }).find("garbage.glb"), std::string::npos);
}

}  // namespace
}  // namespace vbc
