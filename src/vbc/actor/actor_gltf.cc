#include "vbc/actor/actor_gltf.h"

#include "vbc/actor/tiny_gltf_vbc.h"

#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "vbc/actor/actor_import.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/json_io.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

constexpr int kFloat = TINYGLTF_COMPONENT_TYPE_FLOAT;
constexpr int kUShort = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
constexpr int kUInt = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
constexpr int kUByte = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;

// Appends raw bytes as a new buffer view (4-byte aligned) and an accessor over it.
int AddAccessor(tinygltf::Model* model, const void* data, size_t bytes, int component_type,
                int type, size_t count, int target, bool with_bounds = false,
                const std::vector<double>& min = {}, const std::vector<double>& max = {}) {
  auto& buffer = model->buffers[0].data;
  while (buffer.size() % 4) buffer.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  view.byteLength = bytes;
  if (target) view.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buffer.insert(buffer.end(), p, p + bytes);
  model->bufferViews.push_back(view);
  tinygltf::Accessor accessor;
  accessor.bufferView = static_cast<int>(model->bufferViews.size()) - 1;
  accessor.componentType = component_type;
  accessor.type = type;
  accessor.count = count;
  if (with_bounds) {
    accessor.minValues = min;
    accessor.maxValues = max;
  }
  model->accessors.push_back(accessor);
  return static_cast<int>(model->accessors.size()) - 1;
}

template <typename T>
std::vector<T> ReadAccessor(const tinygltf::Model& model, int index, int component_type, int type,
                            size_t expected_count, const std::string& source, const char* what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
    throw InputError(source, what, "accessor missing");
  }
  const tinygltf::Accessor& a = model.accessors[index];
  const int components = tinygltf::GetNumComponentsInType(type);
  if (a.componentType != component_type || a.type != type ||
      (expected_count && a.count != expected_count) || a.bufferView < 0) {
    throw InputError(source, what, "accessor has an unexpected type or count");
  }
  const tinygltf::BufferView& view = model.bufferViews[a.bufferView];
  const auto& data = model.buffers[view.buffer].data;
  const size_t element = sizeof(T);
  const size_t stride = view.byteStride ? view.byteStride : element;
  const size_t begin = view.byteOffset + a.byteOffset;
  if (begin + (a.count ? (a.count - 1) * stride + element : 0) > data.size()) {
    throw InputError(source, what, "accessor reads past the end of the buffer");
  }
  (void)components;
  std::vector<T> out(a.count);
  for (size_t i = 0; i < a.count; ++i) std::memcpy(static_cast<void*>(&out[i]), data.data() + begin + i * stride, element);
  return out;
}

// tinygltf must not decode images itself: vbc decodes the embedded PNG with OpenCV.
bool KeepImageBytes(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                    const unsigned char*, int, void*) {
  return true;
}

}  // namespace

std::string ActorGlbBytes(const Actor& actor) {
  const Mesh& mesh = actor.mesh;
  const int n = mesh.num_vertices();
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "vbc";
  model.buffers.resize(1);

  // Vertex attributes.
  Vec3f lo = Vec3f::Constant(1e30f), hi = Vec3f::Constant(-1e30f);
  for (const Vec3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  tinygltf::Primitive prototype;
  prototype.mode = TINYGLTF_MODE_TRIANGLES;
  prototype.attributes["POSITION"] =
      AddAccessor(&model, mesh.positions.data(), n * sizeof(Vec3f), kFloat, TINYGLTF_TYPE_VEC3, n,
                  TINYGLTF_TARGET_ARRAY_BUFFER, true, {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
  prototype.attributes["NORMAL"] = AddAccessor(&model, mesh.normals.data(), n * sizeof(Vec3f),
                                               kFloat, TINYGLTF_TYPE_VEC3, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prototype.attributes["TEXCOORD_0"] = AddAccessor(&model, mesh.uvs.data(), n * sizeof(Vec2f),
                                                   kFloat, TINYGLTF_TYPE_VEC2, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<uint16_t> joints(4 * n);
  std::vector<float> weights(4 * n);
  for (int v = 0; v < n; ++v) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      joints[4 * v + k] = static_cast<uint16_t>(actor.weights.joints[v][k]);
      weights[4 * v + k] = actor.weights.weights[v][k];
    }
  }
  prototype.attributes["JOINTS_0"] = AddAccessor(&model, joints.data(), joints.size() * 2, kUShort,
                                                 TINYGLTF_TYPE_VEC4, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prototype.attributes["WEIGHTS_0"] = AddAccessor(&model, weights.data(), weights.size() * 4, kFloat,
                                                  TINYGLTF_TYPE_VEC4, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  prototype.attributes["_VBC_PART"] = AddAccessor(&model, actor.vertex_parts.data(), n, kUByte,
                                                  TINYGLTF_TYPE_SCALAR, n, TINYGLTF_TARGET_ARRAY_BUFFER);
  std::vector<uint32_t> weld(mesh.weld.begin(), mesh.weld.end());
  prototype.attributes["_VBC_WELD"] = AddAccessor(&model, weld.data(), n * 4, kUInt,
                                                  TINYGLTF_TYPE_SCALAR, n, TINYGLTF_TARGET_ARRAY_BUFFER);

  // Materials and their textures (embedded PNG).
  const int num_materials = std::max<int>(1, static_cast<int>(mesh.materials.size()));
  for (int m = 0; m < num_materials; ++m) {
    tinygltf::Material material;
    const Material* src = m < static_cast<int>(mesh.materials.size()) ? &mesh.materials[m] : nullptr;
    material.name = src ? src->name : "default";
    const Vec3f c = src ? src->base_color : Vec3f(0.8f, 0.8f, 0.8f);
    material.pbrMetallicRoughness.baseColorFactor = {c.x(), c.y(), c.z(), 1.0};
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.8;
    if (src && !src->texture.empty()) {
      std::vector<unsigned char> png;
      if (!cv::imencode(".png", src->texture, png)) throw InputError(fmt::format("actor '{}': cannot encode the texture of material '{}'", actor.name, material.name));
      auto& buffer = model.buffers[0].data;
      while (buffer.size() % 4) buffer.push_back(0);
      tinygltf::BufferView view;
      view.buffer = 0;
      view.byteOffset = buffer.size();
      view.byteLength = png.size();
      buffer.insert(buffer.end(), png.begin(), png.end());
      model.bufferViews.push_back(view);
      tinygltf::Image image;
      image.name = material.name;
      image.mimeType = "image/png";
      image.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
      model.images.push_back(image);
      tinygltf::Texture texture;
      texture.source = static_cast<int>(model.images.size()) - 1;
      model.textures.push_back(texture);
      material.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(model.textures.size()) - 1;
    }
    model.materials.push_back(material);
  }

  // One primitive per material run (faces are grouped by material).
  tinygltf::Mesh gmesh;
  gmesh.name = actor.name.empty() ? "actor" : actor.name;
  for (int f = 0; f < mesh.num_faces();) {
    const int m = mesh.face_materials.empty() ? 0 : mesh.face_materials[f];
    int end = f;
    while (end < mesh.num_faces() && (mesh.face_materials.empty() ? 0 : mesh.face_materials[end]) == m) ++end;
    std::vector<uint32_t> indices;
    for (int g = f; g < end; ++g) {
      for (int k = 0; k < 3; ++k) indices.push_back(static_cast<uint32_t>(mesh.faces[g][k]));
    }
    tinygltf::Primitive primitive = prototype;
    primitive.indices = AddAccessor(&model, indices.data(), indices.size() * 4, kUInt, TINYGLTF_TYPE_SCALAR,
                                    indices.size(), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    primitive.material = m;
    gmesh.primitives.push_back(primitive);
    f = end;
  }
  model.meshes.push_back(gmesh);

  // Joints as nodes (node j+1 is joint j; node 0 holds the mesh).
  const Skeleton& skel = actor.skeleton;
  tinygltf::Node mesh_node;
  mesh_node.name = gmesh.name;
  mesh_node.mesh = 0;
  mesh_node.skin = 0;
  model.nodes.push_back(mesh_node);
  tinygltf::Skin skin;
  const std::vector<Rigid3d> rest = RestWorldFromJoint(skel);
  std::vector<float> inverse_bind;
  for (int j = 0; j < skel.num_joints(); ++j) {
    tinygltf::Node node;
    node.name = skel.joint_names[j];
    const Vec3d& t = skel.rest_offsets[j];
    const Quatd& q = skel.rest_rotations[j];
    node.translation = {t.x(), t.y(), t.z()};
    node.rotation = {q.x(), q.y(), q.z(), q.w()};
    model.nodes.push_back(node);
    skin.joints.push_back(j + 1);
    const Mat4d ib = rest[j].inverse().matrix();
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) inverse_bind.push_back(static_cast<float>(ib(r, c)));  // column-major
  }
  for (int j = 1; j < skel.num_joints(); ++j) model.nodes[skel.parents[j] + 1].children.push_back(j + 1);
  skin.skeleton = 1;
  skin.inverseBindMatrices = AddAccessor(&model, inverse_bind.data(), inverse_bind.size() * 4, kFloat,
                                         TINYGLTF_TYPE_MAT4, skel.num_joints(), 0);
  model.skins.push_back(skin);
  tinygltf::Scene scene;
  scene.nodes = {0, 1};

  // vbc extras.
  nlohmann::json vbc;
  vbc["format"] = "vbc-actor";
  vbc["version"] = 1;
  vbc["name"] = actor.name;
  vbc["joint_convention"] = actor.joint_convention;
  nlohmann::json canonical = nlohmann::json::object();
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    canonical[CanonicalJointName(static_cast<CanonicalJoint>(c))] = skel.joint_names[actor.canonical_joints[c]];
  }
  vbc["canonical_joints"] = canonical;
  vbc["head_faces"] = actor.head_faces;
  vbc["face_faces"] = actor.face_faces;
  vbc["metadata"] = actor.metadata;
  std::string extras_error;
  nlohmann::json extras = {{"vbc", vbc}};
  scene.extras = tinygltf::Value(tinygltf::Value::Object());
  {
    // tinygltf::Value has no JSON parser of its own: build it from nlohmann::json recursively.
    std::function<tinygltf::Value(const nlohmann::json&)> convert = [&](const nlohmann::json& j) -> tinygltf::Value {
      if (j.is_object()) {
        tinygltf::Value::Object o;
        for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = convert(it.value());
        return tinygltf::Value(std::move(o));
      }
      if (j.is_array()) {
        tinygltf::Value::Array a;
        for (const auto& e : j) a.push_back(convert(e));
        return tinygltf::Value(std::move(a));
      }
      if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
      if (j.is_number_integer() || j.is_number_unsigned()) return tinygltf::Value(j.get<int>());
      if (j.is_number_float()) return tinygltf::Value(j.get<double>());
      if (j.is_string()) return tinygltf::Value(j.get<std::string>());
      return tinygltf::Value();
    };
    scene.extras = convert(extras);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, stream, false, true))
    throw InputError(fmt::format("actor '{}': tinygltf failed to serialize it", actor.name));
  return stream.str();
}

void SaveActorGlb(const Actor& actor, const fs::path& path) { WriteBytesAtomically(path, ActorGlbBytes(actor)); }

namespace {

nlohmann::json ValueToJson(const tinygltf::Value& v) {
  if (v.IsObject()) {
    nlohmann::json o = nlohmann::json::object();
    for (const auto& key : v.Keys()) o[key] = ValueToJson(v.Get(key));
    return o;
  }
  if (v.IsArray()) {
    nlohmann::json a = nlohmann::json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) a.push_back(ValueToJson(v.Get(static_cast<int>(i))));
    return a;
  }
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  return nullptr;
}

// extras.vbc[key]: face indices, each in [0, num_faces); absent = none.
std::vector<int> FaceIndices(const nlohmann::json& vbc, const std::string& key, int num_faces,
                             const std::string& source) {
  std::vector<int> faces;
  if (!vbc.contains(key)) return faces;
  const nlohmann::json& array = vbc.at(key);
  if (!array.is_array()) throw InputError(source, "extras.vbc." + key, "an array of face indices expected");
  for (size_t i = 0; i < array.size(); ++i) {
    faces.push_back(static_cast<int>(
        JsonToInt(array[i], source, fmt::format("extras.vbc.{}[{}]", key, i), 0, int64_t{num_faces} - 1)));
  }
  return faces;
}

bool LoadModel(const fs::path& path, tinygltf::Model* model, std::string* error) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(KeepImageBytes, nullptr);
  std::string warning;
  return loader.LoadBinaryFromFile(model, error, &warning, path.string());
}

}  // namespace

bool IsVbcActorFile(const fs::path& path) {
  if (path.extension() != ".glb" || !fs::is_regular_file(path)) return false;
  tinygltf::Model model;
  std::string error;
  if (!LoadModel(path, &model, &error) || model.scenes.empty()) return false;
  const tinygltf::Value& extras = model.scenes[0].extras;
  return extras.IsObject() && extras.Has("vbc");
}

Actor LoadActorGlb(const fs::path& path) {
  const std::string source = path.string();
  CheckInputFile(path);
  tinygltf::Model model;
  std::string error;
  if (!LoadModel(path, &model, &error)) throw InputError(source, "", "not a readable glTF binary: " + error);
  if (model.scenes.empty() || !model.scenes[0].extras.Has("vbc")) {
    throw InputError(source, "", "not a vbc actor (no vbc extras); import it with `vbc actor import`");
  }
  const nlohmann::json vbc = ValueToJson(model.scenes[0].extras.Get("vbc"));
  if (!JsonStringIs(vbc, "format", "vbc-actor") || !vbc.contains("version") || vbc["version"] != 1) {
    throw InputError(source, "extras.vbc", "unsupported format or version");
  }
  if (model.meshes.size() != 1 || model.meshes[0].primitives.empty() || model.skins.size() != 1) {
    throw InputError(source, "", "expected one skinned mesh");
  }
  Actor actor;
  actor.name = GetJsonFieldOr<std::string>(vbc, "name", "", source);
  actor.joint_convention = GetJsonFieldOr<std::string>(vbc, "joint_convention", "", source);
  actor.metadata = vbc.value("metadata", nlohmann::json::object());
  Mesh& mesh = actor.mesh;
  const tinygltf::Primitive& first = model.meshes[0].primitives[0];
  auto attribute = [&](const char* name) {
    auto it = first.attributes.find(name);
    if (it == first.attributes.end()) throw InputError(source, std::string("attribute ") + name, "missing");
    return it->second;
  };
  mesh.positions = ReadAccessor<Vec3f>(model, attribute("POSITION"), kFloat, TINYGLTF_TYPE_VEC3, 0, source, "POSITION");
  const size_t n = mesh.positions.size();
  mesh.normals = ReadAccessor<Vec3f>(model, attribute("NORMAL"), kFloat, TINYGLTF_TYPE_VEC3, n, source, "NORMAL");
  mesh.uvs = ReadAccessor<Vec2f>(model, attribute("TEXCOORD_0"), kFloat, TINYGLTF_TYPE_VEC2, n, source, "TEXCOORD_0");
  const auto joints = ReadAccessor<std::array<uint16_t, 4>>(model, attribute("JOINTS_0"), kUShort, TINYGLTF_TYPE_VEC4, n, source, "JOINTS_0");
  const auto weights = ReadAccessor<std::array<float, 4>>(model, attribute("WEIGHTS_0"), kFloat, TINYGLTF_TYPE_VEC4, n, source, "WEIGHTS_0");
  actor.vertex_parts = ReadAccessor<uint8_t>(model, attribute("_VBC_PART"), kUByte, TINYGLTF_TYPE_SCALAR, n, source, "_VBC_PART");
  const auto weld = ReadAccessor<uint32_t>(model, attribute("_VBC_WELD"), kUInt, TINYGLTF_TYPE_SCALAR, n, source, "_VBC_WELD");
  mesh.weld.assign(weld.begin(), weld.end());
  actor.weights.joints.resize(n);
  actor.weights.weights.resize(n);
  for (size_t v = 0; v < n; ++v) {
    for (int k = 0; k < kMaxInfluences; ++k) {
      actor.weights.joints[v][k] = joints[v][k];
      actor.weights.weights[v][k] = weights[v][k];
    }
  }
  for (const tinygltf::Primitive& p : model.meshes[0].primitives) {
    const auto indices = ReadAccessor<uint32_t>(model, p.indices, kUInt, TINYGLTF_TYPE_SCALAR, 0, source, "indices");
    if (indices.size() % 3) throw InputError(source, "indices", "count is not a multiple of 3");
    for (size_t i = 0; i < indices.size(); i += 3) {
      for (int k = 0; k < 3; ++k) {
        if (indices[i + k] >= n) throw InputError(source, "indices", "vertex index out of range");
      }
      mesh.faces.emplace_back(indices[i], indices[i + 1], indices[i + 2]);
      mesh.face_materials.push_back(std::max(0, p.material));
    }
  }
  for (const tinygltf::Material& m : model.materials) {
    Material material;
    material.name = m.name;
    const auto& c = m.pbrMetallicRoughness.baseColorFactor;
    material.base_color = Vec3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
    const int t = m.pbrMetallicRoughness.baseColorTexture.index;
    if (t >= 0) {
      const tinygltf::Image& image = model.images.at(model.textures.at(t).source);
      const tinygltf::BufferView& view = model.bufferViews.at(image.bufferView);
      const auto& data = model.buffers.at(view.buffer).data;
      cv::Mat bytes(1, static_cast<int>(view.byteLength), CV_8UC1,
                    const_cast<unsigned char*>(data.data() + view.byteOffset));
      material.texture = cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (material.texture.empty()) throw InputError(source, "material '" + m.name + "'", "texture cannot be decoded");
    }
    mesh.materials.push_back(std::move(material));
  }

  // Skeleton from the skin's joint nodes.
  const tinygltf::Skin& skin = model.skins[0];
  std::map<int, int> joint_of_node;
  for (size_t j = 0; j < skin.joints.size(); ++j) joint_of_node[skin.joints[j]] = static_cast<int>(j);
  Skeleton& skel = actor.skeleton;
  skel.parents.assign(skin.joints.size(), -1);
  for (size_t j = 0; j < skin.joints.size(); ++j) {
    const tinygltf::Node& node = model.nodes.at(skin.joints[j]);
    skel.joint_names.push_back(node.name);
    const auto& t = node.translation;
    const auto& r = node.rotation;
    skel.rest_offsets.push_back(t.size() == 3 ? Vec3d(t[0], t[1], t[2]) : Vec3d::Zero());
    skel.rest_rotations.push_back(r.size() == 4 ? Quatd(r[3], r[0], r[1], r[2]) : Quatd::Identity());
    for (int child : node.children) {
      auto it = joint_of_node.find(child);
      if (it != joint_of_node.end()) skel.parents[it->second] = static_cast<int>(j);
    }
  }
  try {
    skel.Validate();
    mesh.Validate();
  } catch (const LogicError& e) {
    throw InputError(source, "", std::string("inconsistent actor: ") + e.what());
  }
  const nlohmann::json canonical = GetJsonFieldOr<nlohmann::json>(vbc, "canonical_joints", nlohmann::json::object(), source);
  for (int c = 0; c < kNumCanonicalJoints; ++c) {
    const char* name = CanonicalJointName(static_cast<CanonicalJoint>(c));
    const int j = skel.FindJoint(GetJsonFieldOr<std::string>(canonical, name, "", source));
    if (j < 0) throw InputError(source, "extras.vbc.canonical_joints", std::string("no joint for ") + name);
    actor.canonical_joints[c] = j;
  }
  actor.head_faces = FaceIndices(vbc, "head_faces", mesh.num_faces(), source);
  actor.face_faces = FaceIndices(vbc, "face_faces", mesh.num_faces(), source);
  actor.face_parts = FaceBodyParts(mesh, actor.vertex_parts);
  return actor;
}

Actor LoadActor(const fs::path& path) {
  if (IsVbcActorFile(path)) return LoadActorGlb(path);
  return ImportRiggedActor(ActorImportOptions{}, path);
}

}  // namespace vbc
