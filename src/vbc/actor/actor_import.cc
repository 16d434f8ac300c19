#include "vbc/actor/actor_import.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

void ActorImportOptions::Check() const {
  if (!(unit_scale > 0) || !std::isfinite(unit_scale))
    VBC_THROW_INPUT("unit_scale = {} must be a positive number", unit_scale);
  if (!(weld_tolerance >= 0)) VBC_THROW_INPUT("weld_tolerance = {} must be >= 0", weld_tolerance);
}

namespace {

Mat4d ToEigen(const aiMatrix4x4& m) {
  Mat4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

Mat4d GlobalTransform(const aiNode* node) {
  Mat4d t = Mat4d::Identity();
  for (const aiNode* n = node; n != nullptr; n = n->mParent) t = ToEigen(n->mTransformation) * t;
  return t;
}

// Splits an affine 4x4 into rotation and translation, dropping scale and shear (polar
// decomposition through the SVD).
Rigid3d RigidPart(const Mat4d& m, double unit_scale) {
  Eigen::JacobiSVD<Mat3d> svd(m.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d r = svd.matrixU() * svd.matrixV().transpose();
  if (r.determinant() < 0) {
    Mat3d u = svd.matrixU();
    u.col(2) *= -1;
    r = u * svd.matrixV().transpose();
  }
  Rigid3d t = Rigid3d::Identity();
  t.linear() = r;
  t.translation() = unit_scale * m.topRightCorner<3, 1>();
  return t;
}

void CollectNodes(const aiNode* node, std::map<std::string, const aiNode*>* by_name) {
  by_name->emplace(node->mName.C_Str(), node);
  for (unsigned i = 0; i < node->mNumChildren; ++i) CollectNodes(node->mChildren[i], by_name);
}

void CollectMeshNodes(const aiNode* node, std::vector<std::pair<const aiNode*, unsigned>>* out) {
  for (unsigned i = 0; i < node->mNumMeshes; ++i) out->emplace_back(node, node->mMeshes[i]);
  for (unsigned i = 0; i < node->mNumChildren; ++i) CollectMeshNodes(node->mChildren[i], out);
}

// Loads the diffuse texture of a material: embedded ("*N" or by name) or a file next to the model.
cv::Mat LoadDiffuseTexture(const aiScene* scene, const aiMaterial* material, const fs::path& model,
                           bool require, std::string* description) {
  aiString tex_path;
  if (material->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) != AI_SUCCESS &&
      material->GetTexture(aiTextureType_BASE_COLOR, 0, &tex_path) != AI_SUCCESS) {
    return {};
  }
  const std::string name = tex_path.C_Str();
  *description = name;
  if (const aiTexture* embedded = scene->GetEmbeddedTexture(tex_path.C_Str())) {
    cv::Mat image;
    if (embedded->mHeight == 0) {  // compressed (PNG/JPEG bytes)
      cv::Mat bytes(1, static_cast<int>(embedded->mWidth), CV_8UC1,
                    const_cast<aiTexel*>(embedded->pcData));
      image = cv::imdecode(bytes, cv::IMREAD_COLOR);
    } else {  // raw BGRA texels
      cv::Mat bgra(static_cast<int>(embedded->mHeight), static_cast<int>(embedded->mWidth),
                   CV_8UC4, const_cast<aiTexel*>(embedded->pcData));
      cv::cvtColor(bgra, image, cv::COLOR_BGRA2BGR);
    }
    if (image.empty()) {
      throw InputError(model.string(), "texture '" + name + "'", "embedded image cannot be decoded");
    }
    return image;
  }
  std::string relative = name;
  std::replace(relative.begin(), relative.end(), '\\', '/');
  const fs::path file = model.parent_path() / relative;
  cv::Mat image = fs::exists(file) ? cv::imread(file.string(), cv::IMREAD_COLOR) : cv::Mat();
  if (image.empty()) {
    const std::string problem = fs::exists(file) ? "texture file cannot be decoded: " + file.string()
                                                 : "texture file missing: " + file.string();
    if (require) throw InputError(model.string(), "material '" + std::string(material->GetName().C_Str()) + "'", problem);
    VBC_LOG_WARN("{}: {} (using the base colour)", model.string(), problem);
  }
  return image;
}

}  // namespace

ImportedScene ImportScene(const ActorImportOptions& options, const fs::path& path) {
  options.Check();
  const std::string source = path.string();
  CheckInputFile(path);
  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  importer.SetPropertyInteger(AI_CONFIG_PP_LBW_MAX_WEIGHTS, kMaxInfluences);
  const aiScene* scene = importer.ReadFile(
      path.string(), aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_LimitBoneWeights | aiProcess_SortByPType |
                         aiProcess_ValidateDataStructure);
  if (scene == nullptr) {
    throw InputError(source, "", std::string("cannot import: ") + importer.GetErrorString());
  }
  if (scene->mNumMeshes == 0) throw InputError(source, "", "contains no mesh");

  // Materials, with their textures.
  ImportedScene out;
  Mesh& mesh = out.mesh;
  for (unsigned m = 0; m < scene->mNumMaterials; ++m) {
    const aiMaterial* material = scene->mMaterials[m];
    Material mat;
    mat.name = material->GetName().C_Str();
    aiColor4D color;
    if (material->Get(AI_MATKEY_BASE_COLOR, color) == AI_SUCCESS ||
        material->Get(AI_MATKEY_COLOR_DIFFUSE, color) == AI_SUCCESS) {
      mat.base_color = Vec3f(color.r, color.g, color.b);
    }
    std::string description;
    mat.texture = LoadDiffuseTexture(scene, material, path, options.require_textures, &description);
    mesh.materials.push_back(std::move(mat));
  }

  std::map<std::string, const aiNode*> nodes;
  CollectNodes(scene->mRootNode, &nodes);
  std::vector<std::pair<const aiNode*, unsigned>> mesh_nodes;
  CollectMeshNodes(scene->mRootNode, &mesh_nodes);

  // Bones: every aiBone name across meshes, with its bind pose (world_from_bone at bind).
  std::map<std::string, Mat4d> bind_world_from_bone;
  for (const auto& [node, mi] : mesh_nodes) {
    const aiMesh* am = scene->mMeshes[mi];
    const Mat4d world_from_mesh = GlobalTransform(node);
    for (unsigned b = 0; b < am->mNumBones; ++b) {
      const aiBone* bone = am->mBones[b];
      bind_world_from_bone.emplace(bone->mName.C_Str(),
                                   world_from_mesh * ToEigen(bone->mOffsetMatrix).inverse());
    }
  }
  out.rigged = !bind_world_from_bone.empty();

  // Skeleton: the bone nodes plus their ancestors below the lowest common ancestor, parents first.
  std::vector<const aiNode*> joint_nodes;
  std::map<const aiNode*, int> joint_index;
  if (out.rigged) {
    std::set<const aiNode*> needed;
    for (const auto& [name, unused] : bind_world_from_bone) {
      auto it = nodes.find(name);
      if (it == nodes.end()) throw InputError(source, "bone '" + name + "'", "has no node in the scene");
      needed.insert(it->second);
    }
    // Add ancestors up to (not including) the scene root, then drop the chain above the first
    // node that has more than one needed descendant or is itself a bone.
    std::set<const aiNode*> with_ancestors = needed;
    for (const aiNode* n : needed) {
      for (const aiNode* p = n->mParent; p != nullptr && p != scene->mRootNode; p = p->mParent) with_ancestors.insert(p);
    }
    const aiNode* top = scene->mRootNode;
    while (true) {
      const aiNode* only = nullptr;
      int count = 0;
      for (unsigned i = 0; i < top->mNumChildren; ++i) {
        if (with_ancestors.count(top->mChildren[i])) {
          only = top->mChildren[i];
          ++count;
        }
      }
      if (count != 1 || needed.count(top)) break;
      if (needed.count(only)) {
        top = only;
        break;
      }
      top = only;
    }
    // Depth-first order from `top` over nodes in with_ancestors.
    std::vector<const aiNode*> stack = {top};
    while (!stack.empty()) {
      const aiNode* n = stack.back();
      stack.pop_back();
      if (n != top && !with_ancestors.count(n)) continue;
      joint_index[n] = static_cast<int>(joint_nodes.size());
      joint_nodes.push_back(n);
      for (int i = static_cast<int>(n->mNumChildren) - 1; i >= 0; --i) stack.push_back(n->mChildren[i]);
    }
    Skeleton& skel = out.skeleton;
    std::vector<Rigid3d> world_from_joint(joint_nodes.size());
    for (size_t j = 0; j < joint_nodes.size(); ++j) {
      const aiNode* n = joint_nodes[j];
      auto bind = bind_world_from_bone.find(n->mName.C_Str());
      world_from_joint[j] = RigidPart(bind != bind_world_from_bone.end() ? bind->second : GlobalTransform(n),
                                      options.unit_scale);
      skel.joint_names.push_back(n->mName.C_Str());
      const int parent = j == 0 ? -1 : joint_index.at(n->mParent);
      skel.parents.push_back(parent);
      const Rigid3d parent_from_joint =
          parent < 0 ? world_from_joint[j] : world_from_joint[parent].inverse() * world_from_joint[j];
      skel.rest_offsets.push_back(parent_from_joint.translation());
      skel.rest_rotations.push_back(Quatd(parent_from_joint.linear()).normalized());
    }
    skel.Validate();
  }

  // Geometry, merged in world coordinates.
  std::vector<std::vector<std::pair<int, float>>> influences;
  for (const auto& [node, mi] : mesh_nodes) {
    const aiMesh* am = scene->mMeshes[mi];
    const std::string mesh_name = am->mName.C_Str();
    if (std::any_of(options.skip_meshes.begin(), options.skip_meshes.end(),
                    [&](const std::string& s) { return mesh_name.find(s) != std::string::npos; })) {
      continue;
    }
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;  // points/lines only
    if (!am->HasTextureCoords(0)) {
      throw InputError(source, "mesh '" + mesh_name + "'",
                       "has no texture coordinates (UVs); vbc textures every surface");
    }
    const int mesh_id = static_cast<int>(out.mesh_names.size());
    out.mesh_names.push_back(mesh_name);
    const Mat4d world_from_mesh = GlobalTransform(node);
    const Mat3d normal_matrix = world_from_mesh.topLeftCorner<3, 3>().inverse().transpose();
    const int base = mesh.num_vertices();
    for (unsigned v = 0; v < am->mNumVertices; ++v) {
      const aiVector3D& p = am->mVertices[v];
      const Eigen::Vector4d pw = world_from_mesh * Eigen::Vector4d(p.x, p.y, p.z, 1.0);
      if (!pw.allFinite()) throw InputError(source, fmt::format("mesh '{}' vertex {}", mesh_name, v), "position is NaN or infinite");
      mesh.positions.push_back((options.unit_scale * pw.head<3>()).cast<float>());
      Vec3d n = am->HasNormals() ? Vec3d(am->mNormals[v].x, am->mNormals[v].y, am->mNormals[v].z) : Vec3d::Zero();
      n = normal_matrix * n;
      mesh.normals.push_back(n.norm() > 0 ? Vec3f(n.normalized().cast<float>()) : Vec3f(Vec3f::Zero()));
      const aiVector3D& uv = am->mTextureCoords[0][v];
      // Assimp gives OpenGL-style v (origin bottom-left) for every format; ours is v down.
      mesh.uvs.emplace_back(uv.x, 1.0f - uv.y);
      out.vertex_mesh.push_back(mesh_id);
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      mesh.faces.emplace_back(base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]);
      mesh.face_materials.push_back(static_cast<int>(am->mMaterialIndex));
    }
    if (out.rigged) {
      influences.resize(mesh.positions.size());
      for (unsigned b = 0; b < am->mNumBones; ++b) {
        const aiBone* bone = am->mBones[b];
        const int j = joint_index.at(nodes.at(bone->mName.C_Str()));
        for (unsigned k = 0; k < bone->mNumWeights; ++k) {
          const aiVertexWeight& w = bone->mWeights[k];
          if (w.mVertexId >= am->mNumVertices) throw InputError(source, "bone '" + std::string(bone->mName.C_Str()) + "'", "weight for a vertex outside the mesh");
          influences[base + w.mVertexId].emplace_back(j, w.mWeight);
        }
      }
    }
  }
  if (mesh.faces.empty()) throw InputError(source, "", "contains no triangles");

  // Faces grouped by material (stable), so the glTF round trip keeps face order.
  std::vector<int> order(mesh.faces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return mesh.face_materials[a] < mesh.face_materials[b]; });
  std::vector<Vec3i> faces(order.size());
  std::vector<int> face_materials(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    faces[i] = mesh.faces[order[i]];
    face_materials[i] = mesh.face_materials[order[i]];
  }
  mesh.faces = std::move(faces);
  mesh.face_materials = std::move(face_materials);

  // Keep only the materials some face uses (Assimp adds a default material to some formats).
  std::vector<int> remap(mesh.materials.size(), -1);
  std::vector<Material> used;
  for (int& m : mesh.face_materials) {
    if (remap[m] < 0) {
      remap[m] = static_cast<int>(used.size());
      used.push_back(mesh.materials[m]);
    }
    m = remap[m];
  }
  mesh.materials = std::move(used);

  mesh.weld = WeldByPosition(mesh.positions, static_cast<float>(options.weld_tolerance));
  // Fill in normals where the file had none.
  bool missing_normals = false;
  for (const Vec3f& n : mesh.normals) missing_normals |= n.squaredNorm() == 0;
  if (missing_normals) mesh.normals = ComputeVertexNormals(mesh.positions, mesh.faces, mesh.weld);
  mesh.Validate();

  if (out.rigged) {
    const int n = mesh.num_vertices();
    out.weights.joints.assign(n, {0, 0, 0, 0});
    out.weights.weights.assign(n, {0.f, 0.f, 0.f, 0.f});
    for (int v = 0; v < n; ++v) {
      auto& list = influences[v];
      std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
      for (int k = 0; k < std::min<int>(kMaxInfluences, static_cast<int>(list.size())); ++k) {
        out.weights.joints[v][k] = list[k].first;
        out.weights.weights[v][k] = list[k].second;
      }
    }
    out.renormalized_vertices = RenormalizeWeights(&out.weights, 0);
  }
  return out;
}

Actor ImportRiggedActor(const ActorImportOptions& options, const fs::path& path) {
  ImportedScene scene = ImportScene(options, path);
  if (!scene.rigged) {
    throw InputError(path.string(), "",
                     "has no skeleton with skin weights; build an actor from it with "
                     "`vbc actor build --mesh FILE --joints JOINTS.json` (bone-heat weights)");
  }
  Actor actor;
  actor.name = path.stem().string();
  actor.mesh = std::move(scene.mesh);
  actor.skeleton = std::move(scene.skeleton);
  actor.weights = std::move(scene.weights);
  actor.metadata["source"] = path.string();
  actor.metadata["renormalized_vertices"] = scene.renormalized_vertices;
  FinalizeActor(path.string(), &actor);
  return actor;
}

}  // namespace vbc
