// An actor: rest-pose mesh, skeleton, skin weights, canonical joints, body parts, head facets.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vbc/body/body_parts.h"
#include "vbc/body/mesh.h"
#include "vbc/body/skeleton.h"
#include "vbc/body/skinning.h"

namespace vbc {

struct Actor {
  std::string name;
  Mesh mesh;  // rest pose, metres, +Y up, facing +Z, feet on y = 0
  Skeleton skeleton;
  SkinWeights weights;
  std::string joint_convention;        // e.g. "cmu_mb"
  CanonicalJointMap canonical_joints{};  // skeleton joint index per canonical joint
  std::vector<uint8_t> vertex_parts;   // BodyPart per vertex
  std::vector<uint8_t> face_parts;     // BodyPart per face
  std::vector<int> head_faces;         // faces of the head part
  std::vector<int> face_faces;         // front-of-head subset (drives head retrieval)
  nlohmann::json metadata = nlohmann::json::object();  // provenance, rest pose name, ...
};

// Derives canonical joints, body parts and head facets from skeleton, weights and mesh.
// `source` names the file for errors.
void FinalizeActor(const std::string& source, Actor* actor);

// Posed mesh positions and normals (LBS).
void PoseActorMesh(const Actor& actor, const Pose& pose, std::vector<Vec3f>* positions,
                   std::vector<Vec3f>* normals);

}  // namespace vbc
