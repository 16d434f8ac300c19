#include "vbc/actor/actor_import.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/actor_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

fs::path SharedActor() { return testing::SharedDataDir() / "actors/mh-male-casual/actor.glb"; }

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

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
  testing::ExpectSameActor(a, LoadActorGlb(path));
}

// head_faces with out-of-range indices were accepted (issue 26).
TEST(ActorGltf, FaceIndicesOutsideTheMeshAreAnInputError) {
  VBC_REQUIRE_FILE(SharedActor());
  Actor a = ImportRiggedActor({}, SharedActor());
  const int faces = a.mesh.num_faces();
  a.head_faces.push_back(faces);
  const fs::path path = testing::TempDir("actor_gltf") / "bad_head_faces.glb";
  SaveActorGlb(a, path);
  const std::string message = testing::InputErrorMessage([&] { LoadActorGlb(path); });
  EXPECT_NE(message.find(fmt::format("{}: field 'extras.vbc.head_faces[{}]': {} is outside the allowed range [0, {}]",
                                     path.string(), a.head_faces.size() - 1, faces, faces - 1)),
            std::string::npos)
      << message;
}

// A .glb that is a link to /dev/zero is refused before anything reads it.
TEST(ActorGltf, LinkToADeviceIsAnInputError) {
  const fs::path link = testing::TempDir("actor_gltf") / "zero.glb";
  fs::remove(link);
  fs::create_symlink("/dev/zero", link);
  const std::string message = testing::InputErrorMessage([&] { LoadActor(link); });
  EXPECT_NE(message.find(link.string() + ": is not a regular file"), std::string::npos) << message;
}

TEST(ActorImport, MeshWithoutUvsIsAnError) {
  const fs::path dir = testing::TempDir("actor_bad");
  WriteText(dir / "no_uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string m = testing::InputErrorMessage([&] { ImportScene({}, dir / "no_uv.obj"); });
  EXPECT_NE(m.find("no_uv.obj"), std::string::npos) << m;
  EXPECT_NE(m.find("no texture coordinates"), std::string::npos) << m;
}

TEST(ActorImport, MissingTextureFileIsAnError) {
  const fs::path dir = testing::TempDir("actor_bad");
  WriteText(dir / "tex.mtl", "newmtl skin\nKd 1 1 1\nmap_Kd missing_texture.png\n");
  WriteText(dir / "tex.obj", "mtllib tex.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n");
  const std::string m = testing::InputErrorMessage([&] { ImportScene({}, dir / "tex.obj"); });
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
  const std::string m = testing::InputErrorMessage([&] { ImportRiggedActor({}, dir / "tri.obj"); });
  EXPECT_NE(m.find("no skeleton"), std::string::npos) << m;
  EXPECT_NE(testing::InputErrorMessage([&] { ImportScene({}, dir / "absent.glb"); }).find("no such file"), std::string::npos);
  WriteText(dir / "garbage.glb", "this is not gltf");
  EXPECT_NE(testing::InputErrorMessage([&] { LoadActor(dir / "garbage.glb"); }).find("garbage.glb"), std::string::npos);
}

}  // namespace
}  // namespace vbc
