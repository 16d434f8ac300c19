// Summaries of an actor for `vbc actor info` (text and a stable JSON object).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vbc/body/actor.h"

namespace vbc {

// Keys: name, vertices, faces, welded_vertices, joints, joint_names, joint_convention,
// canonical_joints (the 16 canonical names found), canonical_joint_map (name -> joint),
// body_parts (distinct labels used), vertices_per_part, unlabelled_vertices,
// max_weight_sum_error, textures, materials, head_faces, face_faces, bbox_min, bbox_max,
// height, metadata.
nlohmann::json ActorInfoJson(const Actor& actor);
std::string ActorInfoText(const Actor& actor);

}  // namespace vbc
