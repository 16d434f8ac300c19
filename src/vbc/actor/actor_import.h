// Importing actors from interchange formats through Assimp (glTF/GLB, FBX, Collada, OBJ, ...).
//
// A rigged asset gives mesh, skeleton and skin weights; an unrigged one gives only the mesh, to
// which a joints file (joints_file.h) and bone-heat weights are added. All meshes of the scene are
// merged into one Mesh in world coordinates (node transforms applied), one material per source
// material, faces grouped by material.
#pragma once

#include <filesystem>
#include <string>

#include "vbc/body/actor.h"

namespace vbc {

struct ActorImportOptions {
  // Scale applied to positions after import (e.g. 0.01 for centimetre FBX); > 0.
  double unit_scale = 1.0;
  // Require a texture for every textured material; a missing file is an error when true, a
  // warning (base colour used instead) when false.
  bool require_textures = true;
  // Weld tolerance in metres for the position topology used by geometry processing; >= 0.
  double weld_tolerance = 1e-6;
  // Mesh names (substrings) to skip, e.g. helper geometry.
  std::vector<std::string> skip_meshes;
  void Check() const;
};

struct ImportedScene {
  Mesh mesh;                 // merged, world coordinates, faces grouped by material
  std::vector<int> vertex_mesh;   // source mesh index of every vertex
  std::vector<std::string> mesh_names;
  bool rigged = false;       // the asset carried a skeleton with weights
  Skeleton skeleton;         // valid when rigged
  SkinWeights weights;       // valid when rigged (renormalized)
  int renormalized_vertices = 0;
};

// Reads any Assimp-supported file. Throws InputError naming the file for: unreadable or
// malformed files, no meshes, a mesh without UVs, a missing texture file, NaN positions,
// weights referring to bones outside the skeleton.
ImportedScene ImportScene(const ActorImportOptions& options, const std::filesystem::path& path);

// Imports a rigged actor (mesh + skeleton + weights) and finalizes it (canonical joints, body
// parts, head facets). Throws InputError when the asset is not rigged.
Actor ImportRiggedActor(const ActorImportOptions& options, const std::filesystem::path& path);

}  // namespace vbc
