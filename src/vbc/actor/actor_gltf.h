// vbc's own actor file: glTF 2.0 binary (.glb) written with tinygltf.
//
// Standard content any glTF viewer shows: one skinned mesh (POSITION, NORMAL, TEXCOORD_0,
// JOINTS_0, WEIGHTS_0), one primitive per material sharing the vertex attributes, textures
// embedded as PNG, joints as nodes with rest translation/rotation and inverse bind matrices.
// vbc's additions: per-vertex attributes `_VBC_PART` (body part, UNSIGNED_BYTE) and `_VBC_WELD`
// (welded position id, UNSIGNED_INT); the scene's extras hold
//   {"vbc": {"format": "vbc-actor", "version": 1, "name", "joint_convention",
//            "canonical_joints": {"pelvis": "Hips", ...}, "head_faces": [...], "face_faces": [...],
//            "metadata": {...}}}
// Faces are stored grouped by material, in the actor's face order, so a load reproduces the actor
// exactly.
#pragma once

#include <filesystem>
#include <string>

#include "vbc/body/actor.h"

namespace vbc {

// Writes the actor atomically. Throws InputError on write failure.
void SaveActorGlb(const Actor& actor, const std::filesystem::path& path);
// The bytes SaveActorGlb writes (the same for the same actor: a database records their SHA-256).
std::string ActorGlbBytes(const Actor& actor);

// Reads a file written by SaveActorGlb. Throws InputError naming the file when it is not a vbc
// actor or is malformed.
Actor LoadActorGlb(const std::filesystem::path& path);

// True when `path` is a .glb carrying vbc's extras.
bool IsVbcActorFile(const std::filesystem::path& path);

// Loads any actor: a vbc .glb directly, anything else through Assimp as a rigged asset.
Actor LoadActor(const std::filesystem::path& path);

}  // namespace vbc
