#include "vbc/actor/actor_info.h"

#include <fmt/format.h>

#include <set>

namespace vbc {

nlohmann::json ActorInfoJson(const Actor& actor) {
  nlohmann::json j;
  j["name"] = actor.name;
  j["vertices"] = actor.mesh.num_vertices();
  j["faces"] = actor.mesh.num_faces();
  j["welded_vertices"] = actor.mesh.num_welded();
  j["joints"] = actor.skeleton.num_joints();
  j["joint_names"] = actor.skeleton.joint_names;
  j["joint_convention"] = actor.joint_convention;
  nlohmann::json names = nlohmann::json::array();
  nlohmann::json map = nlohmann::json::object();
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const int joint = actor.canonical_joints[c];
    if (joint < 0 || joint >= actor.skeleton.num_joints()) continue;
    const char* name = CanonicalJointName(static_cast<CanonicalJoint>(c));
    names.push_back(name);
    map[name] = actor.skeleton.joint_names[joint];
  }
  j["canonical_joints"] = names;
  j["canonical_joint_map"] = map;
  std::set<int> used;
  nlohmann::json per_part = nlohmann::json::object();
  int unlabelled = 0;
  std::vector<int> counts(kNumBodyParts, 0);
  for (uint8_t p : actor.vertex_parts) {
    if (p < kNumBodyParts) {
      used.insert(p);
      ++counts[p];
    } else {
      ++unlabelled;
    }
  }
  unlabelled += actor.mesh.num_vertices() - static_cast<int>(actor.vertex_parts.size());
  for (int p = 0; p < kNumBodyParts; ++p) per_part[BodyPartName(static_cast<BodyPart>(p))] = counts[p];
  j["body_parts"] = used.size();
  j["vertices_per_part"] = per_part;
  j["unlabelled_vertices"] = unlabelled;
  j["max_weight_sum_error"] = actor.weights.MaxWeightSumError();
  int textures = 0;
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : actor.mesh.materials) {
    textures += !m.texture.empty();
    materials.push_back({{"name", m.name},
                         {"texture", m.texture.empty() ? "" : fmt::format("{}x{}", m.texture.cols, m.texture.rows)}});
  }
  j["textures"] = textures;
  j["materials"] = materials;
  j["head_faces"] = actor.head_faces.size();
  j["face_faces"] = actor.face_faces.size();
  const AlignedBox3 box = BoundingBox(actor.mesh.positions);
  j["bbox_min"] = {box.min.x(), box.min.y(), box.min.z()};
  j["bbox_max"] = {box.max.x(), box.max.y(), box.max.z()};
  j["height"] = box.max.y() - box.min.y();
  j["metadata"] = actor.metadata;
  return j;
}

std::string ActorInfoText(const Actor& actor) {
  const nlohmann::json j = ActorInfoJson(actor);
  std::string s;
  s += fmt::format("actor       {}\n", actor.name);
  s += fmt::format("mesh        {} vertices ({} welded), {} faces, height {:.3f} m\n",
                   j["vertices"].get<int>(), j["welded_vertices"].get<int>(), j["faces"].get<int>(),
                   j["height"].get<double>());
  s += fmt::format("skeleton    {} joints, convention {}\n", j["joints"].get<int>(), actor.joint_convention);
  s += fmt::format("canonical   {}/16:", j["canonical_joints"].size());
  for (auto it = j["canonical_joint_map"].begin(); it != j["canonical_joint_map"].end(); ++it) {
    s += fmt::format(" {}={}", it.key(), it.value().get<std::string>());
  }
  s += "\n";
  s += fmt::format("weights     max |sum - 1| = {:.2e}\n", j["max_weight_sum_error"].get<double>());
  s += fmt::format("body parts  {} used, {} unlabelled vertices\n", j["body_parts"].get<int>(),
                   j["unlabelled_vertices"].get<int>());
  for (auto it = j["vertices_per_part"].begin(); it != j["vertices_per_part"].end(); ++it) {
    s += fmt::format("  {:<16} {:>6}\n", it.key(), it.value().get<int>());
  }
  s += fmt::format("head        {} head faces, {} face (front) faces\n", j["head_faces"].get<int>(),
                   j["face_faces"].get<int>());
  s += fmt::format("materials   {} ({} textured)\n", j["materials"].size(), j["textures"].get<int>());
  for (const auto& m : j["materials"]) {
    s += fmt::format("  {:<24} {}\n", m["name"].get<std::string>(),
                     m["texture"].get<std::string>().empty() ? "(no texture)" : m["texture"].get<std::string>());
  }
  return s;
}

}  // namespace vbc
