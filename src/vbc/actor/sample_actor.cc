#include "vbc/actor/sample_actor.h"

#include <map>

#include "vbc/actor/actor_import.h"
#include "vbc/actor/joints_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/paths.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

void ActorBuildOptions::Check() const { bone_heat.Check(); }

namespace {

// The faces and vertices of `mesh` whose vertex flag is set, reindexed, with a fresh weld map.
Mesh SubMesh(const Mesh& mesh, const std::vector<bool>& keep, std::vector<int>* new_to_old) {
  std::vector<int> old_to_new(mesh.num_vertices(), -1);
  Mesh sub;
  new_to_old->clear();
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!keep[v]) continue;
    old_to_new[v] = sub.num_vertices();
    new_to_old->push_back(v);
    sub.positions.push_back(mesh.positions[v]);
    sub.normals.push_back(mesh.normals[v]);
    sub.uvs.push_back(mesh.uvs[v]);
  }
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Vec3i& t = mesh.faces[f];
    if (keep[t[0]] && keep[t[1]] && keep[t[2]]) {
      sub.faces.emplace_back(old_to_new[t[0]], old_to_new[t[1]], old_to_new[t[2]]);
    }
  }
  sub.weld = WeldByPosition(sub.positions);
  return sub;
}

}  // namespace

Actor BuildActorFromMesh(const ActorBuildOptions& options, const fs::path& mesh_file,
                         const fs::path& joints_file, ActorBuildSummary* summary) {
  options.Check();
  Timer timer;
  ActorImportOptions import_options;
  import_options.skip_meshes = options.skip_meshes;
  ImportedScene scene = ImportScene(import_options, mesh_file);
  const JointsFile joints = ReadJointsFile(joints_file);

  Actor actor;
  actor.name = mesh_file.stem().string();
  actor.skeleton = joints.skeleton;
  actor.mesh = std::move(scene.mesh);
  const int n = actor.mesh.num_vertices();

  // Rigid meshes first; everything else gets bone heat.
  std::vector<int> rigid_joint(n, -1);
  for (int v = 0; v < n; ++v) {
    const std::string& name = scene.mesh_names[scene.vertex_mesh[v]];
    for (const auto& [pattern, joint_name] : options.rigid_meshes) {
      if (name.find(pattern) == std::string::npos) continue;
      const int j = actor.skeleton.FindJoint(joint_name);
      if (j < 0) throw InputError(joints_file.string(), "", "rigid mesh '" + pattern + "' names unknown joint '" + joint_name + "'");
      rigid_joint[v] = j;
    }
  }
  std::vector<bool> heat(n);
  for (int v = 0; v < n; ++v) heat[v] = rigid_joint[v] < 0;
  std::vector<int> new_to_old;
  const Mesh body = SubMesh(actor.mesh, heat, &new_to_old);
  if (body.faces.empty()) throw InputError(mesh_file.string(), "", "no mesh left for bone heat");
  BoneHeatSummary heat_summary;
  const SkinWeights body_weights =
      ComputeBoneHeatWeights(options.bone_heat, body, actor.skeleton, joints.tails_in_world, &heat_summary);
  actor.weights.joints.assign(n, {0, 0, 0, 0});
  actor.weights.weights.assign(n, {0.f, 0.f, 0.f, 0.f});
  int rigid = 0;
  for (int v = 0; v < n; ++v) {
    if (rigid_joint[v] >= 0) {
      actor.weights.joints[v] = {rigid_joint[v], 0, 0, 0};
      actor.weights.weights[v] = {1.f, 0.f, 0.f, 0.f};
      ++rigid;
    }
  }
  for (size_t i = 0; i < new_to_old.size(); ++i) {
    actor.weights.joints[new_to_old[i]] = body_weights.joints[i];
    actor.weights.weights[new_to_old[i]] = body_weights.weights[i];
  }
  actor.metadata["source_mesh"] = mesh_file.string();
  actor.metadata["joints_file"] = joints_file.filename().string();
  actor.metadata["weights"] = "bone heat (Baran and Popovic 2007)";
  FinalizeActor(mesh_file.string(), &actor);
  if (summary) {
    summary->bone_heat = heat_summary;
    summary->rigid_vertices = rigid;
    summary->total_ms = timer.ElapsedMs();
  }
  return actor;
}

fs::path DefaultSampleJointsFile() { return VbcDataDir() / "sample_actor" / "joints.json"; }

Actor BuildSampleActor(const SampleActorOptions& options, ActorBuildSummary* summary) {
  if (!fs::exists(options.mesh_file)) {
    throw InputError(options.mesh_file.string(), "",
                     "sample mesh not found; install Debian's assimp-testmodels package "
                     "(scripts/setup does)");
  }
  const fs::path joints_file = options.joints_file.empty() ? DefaultSampleJointsFile() : options.joints_file;
  ActorBuildOptions build = options.build;
  if (build.rigid_meshes.empty()) build.rigid_meshes = {{"eyes", "Head"}};
  ActorBuildSummary local;
  ActorBuildSummary* s = summary ? summary : &local;
  Actor actor = BuildActorFromMesh(build, options.mesh_file, joints_file, s);
  actor.name = "vbc-sample";

  // The outfit goes into the body material (the one without a texture).
  Timer timer;
  const JointsFile joints = ReadJointsFile(joints_file);
  std::map<std::string, Vec3d> heads;
  for (int j = 0; j < joints.skeleton.num_joints(); ++j) heads[joints.skeleton.joint_names[j]] = joints.heads_in_world[j];
  Mesh& mesh = actor.mesh;
  std::vector<int> material_faces(mesh.materials.size(), 0);
  for (int m : mesh.face_materials) ++material_faces[m];
  int body_material = -1;
  for (size_t m = 0; m < mesh.materials.size(); ++m) {
    if (mesh.materials[m].texture.empty() && (body_material < 0 || material_faces[m] > material_faces[body_material])) {
      body_material = static_cast<int>(m);
    }
  }
  if (body_material < 0) throw InputError(options.mesh_file.string(), "", "no untextured body material to paint");
  Mesh body;
  body.positions = mesh.positions;
  body.normals = mesh.normals;
  body.uvs = mesh.uvs;
  body.weld = mesh.weld;
  for (int f = 0; f < mesh.num_faces(); ++f) {
    if (mesh.face_materials[f] == body_material) body.faces.push_back(mesh.faces[f]);
  }
  mesh.materials[body_material].texture = PaintSampleOutfit(options.outfit, body, heads);
  mesh.materials[body_material].name = "vbc_sample_outfit";
  mesh.materials[body_material].base_color = Vec3f(1, 1, 1);
  s->texture_ms = timer.ElapsedMs();
  actor.metadata["texture"] = "procedural outfit (T-shirt, jeans, shoes, hair, face)";
  actor.metadata["rest_pose"] = "A-pose";
  actor.metadata["source"] = "Debian assimp-testmodels human.zae (MakeHuman base mesh)";
  return actor;
}

}  // namespace vbc
