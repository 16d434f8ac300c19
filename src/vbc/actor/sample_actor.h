// Building actors from unrigged meshes (joints file + bone-heat weights), and the sample actor:
// the MakeHuman base mesh of Debian's assimp-testmodels with vbc's joints file
// (data/sample_actor/joints.json), bone-heat weights and a procedurally painted outfit.
#pragma once

#include <filesystem>
#include <map>
#include <string>

#include "vbc/actor/sample_outfit.h"
#include "vbc/body/actor.h"
#include "vbc/body/bone_heat.h"

namespace vbc {

struct ActorBuildOptions {
  BoneHeatOptions bone_heat;
  // Meshes (name substrings) attached rigidly to one joint instead of bone heat, e.g. eyes.
  std::map<std::string, std::string> rigid_meshes;
  // Mesh names (substrings) to leave out entirely.
  std::vector<std::string> skip_meshes;
  void Check() const;
};

struct ActorBuildSummary {
  BoneHeatSummary bone_heat;
  int rigid_vertices = 0;
  double total_ms = 0;
  double texture_ms = 0;
};

// An actor from any mesh file Assimp reads plus a joints file. Throws InputError naming the file.
Actor BuildActorFromMesh(const ActorBuildOptions& options, const std::filesystem::path& mesh_file,
                         const std::filesystem::path& joints_file, ActorBuildSummary* summary);

struct SampleActorOptions {
  // The MakeHuman base mesh installed by Debian's assimp-testmodels.
  std::filesystem::path mesh_file = "/usr/share/assimp/models/Collada/human.zae";
  // Joints file; empty = VbcDataDir()/sample_actor/joints.json.
  std::filesystem::path joints_file;
  OutfitOptions outfit;
  ActorBuildOptions build;
};

std::filesystem::path DefaultSampleJointsFile();

// Builds the sample actor. Deterministic for given options.
Actor BuildSampleActor(const SampleActorOptions& options, ActorBuildSummary* summary);

}  // namespace vbc
