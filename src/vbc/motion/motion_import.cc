#include "vbc/motion/motion_import.h"

#include <assimp/config.h>
#include <assimp/scene.h>

#include <Eigen/SVD>
#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <map>

#include "vbc/body/joint_names.h"
#include "vbc/geometry/rotation.h"
#include "vbc/motion/bvh_validate.h"
#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/limits.h"
#include "vbc/util/logging.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"

namespace vbc {

const char* UpAxisChoiceName(UpAxisChoice choice) {
  switch (choice) {
    case UpAxisChoice::kAuto: return "auto";
    case UpAxisChoice::kY: return "y";
    case UpAxisChoice::kZ: return "z";
  }
  return "?";
}

UpAxisChoice UpAxisChoiceFromName(const std::string& name) {
  for (UpAxisChoice c : {UpAxisChoice::kAuto, UpAxisChoice::kY, UpAxisChoice::kZ}) {
    if (ToLower(name) == UpAxisChoiceName(c)) return c;
  }
  VBC_THROW_INPUT("unknown up axis '{}' (expected one of: auto, y, z)", name);
}

const char* BvhRootOffsetName(BvhRootOffset mode) {
  return mode == BvhRootOffset::kAdd ? "add" : "ignore";
}

BvhRootOffset BvhRootOffsetFromName(const std::string& name) {
  for (BvhRootOffset m : {BvhRootOffset::kAdd, BvhRootOffset::kIgnore}) {
    if (ToLower(name) == BvhRootOffsetName(m)) return m;
  }
  VBC_THROW_INPUT("unknown BVH root offset mode '{}' (expected one of: add, ignore)", name);
}

void MotionImportOptions::Check() const {
  if (animation_index < 0) {
    VBC_THROW_INPUT("MotionImportOptions.animation_index = {}: must be >= 0", animation_index);
  }
  if (!(sample_fps >= 0) || !std::isfinite(sample_fps)) {
    VBC_THROW_INPUT("MotionImportOptions.sample_fps = {}: must be 0 (file rate) or > 0", sample_fps);
  }
}

namespace {

bool IsHelperNode(const std::string& name) { return name.find("$AssimpFbx$") != std::string::npos; }

bool IsEndSiteNode(const std::string& name) {
  auto ends_with = [&](const std::string& s) {
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  return name.find("EndSite") != std::string::npos || name.find("End Site") != std::string::npos ||
         ends_with("_end") || ends_with("_End");
}

Mat4d ToEigen(const aiMatrix4x4& m) {
  Mat4d e;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) e(r, c) = m[r][c];
  }
  return e;
}

Vec3d ToEigen(const aiVector3D& v) { return Vec3d(v.x, v.y, v.z); }
Quatd ToEigen(const aiQuaternion& q) { return Quatd(q.w, q.x, q.y, q.z).normalized(); }

// Nearest rotation to a (possibly scaled) 3x3 matrix.
Quatd RotationOf(const Mat3d& m) {
  Eigen::JacobiSVD<Mat3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3d u = svd.matrixU();
  if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) = -u.col(2);
  return Quatd(u * svd.matrixV().transpose()).normalized();
}

// Frame rates within 0.02% of an integer are snapped to it (BVH ".0083333" -> 120).
double SnapFps(double fps) {
  const double r = std::round(fps);
  return std::abs(fps - r) < 2e-4 * fps ? r : fps;
}

template <typename Key>
size_t KeyBefore(const Key* keys, unsigned n, double t) {
  // Last key with time <= t (0 when t precedes every key).
  const Key* it = std::upper_bound(keys, keys + n, t,
                                   [](double v, const Key& k) { return v < k.mTime; });
  return it == keys ? 0 : static_cast<size_t>(it - keys - 1);
}

Vec3d SampleVector(const aiVectorKey* keys, unsigned n, double t) {
  if (n == 0) return Vec3d::Zero();
  const size_t i = KeyBefore(keys, n, t);
  if (i + 1 >= n || t <= keys[i].mTime) return ToEigen(keys[i].mValue);
  const double span = keys[i + 1].mTime - keys[i].mTime;
  const double a = span > 0 ? (t - keys[i].mTime) / span : 0.0;
  return (1 - a) * ToEigen(keys[i].mValue) + a * ToEigen(keys[i + 1].mValue);
}

Quatd SampleRotation(const aiQuatKey* keys, unsigned n, double t) {
  if (n == 0) return Quatd::Identity();
  const size_t i = KeyBefore(keys, n, t);
  if (i + 1 >= n || t <= keys[i].mTime) return ToEigen(keys[i].mValue);
  const double span = keys[i + 1].mTime - keys[i].mTime;
  const double a = span > 0 ? (t - keys[i].mTime) / span : 0.0;
  return Slerp(ToEigen(keys[i].mValue), ToEigen(keys[i + 1].mValue), a);
}

// Flattened node tree of the scene, parents first.
struct NodeTable {
  std::vector<const aiNode*> nodes;
  std::vector<int> parents;
  std::map<std::string, int> by_name;  // first node of each name
};

void Flatten(const aiNode* node, int parent, NodeTable* table) {
  const int index = static_cast<int>(table->nodes.size());
  table->nodes.push_back(node);
  table->parents.push_back(parent);
  table->by_name.emplace(node->mName.C_Str(), index);
  for (unsigned c = 0; c < node->mNumChildren; ++c) Flatten(node->mChildren[c], index, table);
}

// Rotation taking the file's axes onto vbc's (+Y up, +Z front, +X left-to-right coordinate).
Mat3d UpAxisConversion(const MotionImportOptions& options, const aiScene& scene,
                       const std::string& format, std::string* up_axis_name) {
  Mat3d c = Mat3d::Identity();
  *up_axis_name = "Y";
  if (options.up_axis == UpAxisChoice::kY) return c;
  if (options.up_axis == UpAxisChoice::kZ) {
    *up_axis_name = "Z";
    c << 1, 0, 0, 0, 0, 1, 0, -1, 0;  // +Z -> +Y, -Y -> +Z
    return c;
  }
  if (format != "fbx" || scene.mMetaData == nullptr) return c;
  int up = 1, up_sign = 1, front = 2, front_sign = 1, coord = 0, coord_sign = 1;
  if (!scene.mMetaData->Get("UpAxis", up)) return c;
  scene.mMetaData->Get("UpAxisSign", up_sign);
  scene.mMetaData->Get("FrontAxis", front);
  scene.mMetaData->Get("FrontAxisSign", front_sign);
  scene.mMetaData->Get("CoordAxis", coord);
  scene.mMetaData->Get("CoordAxisSign", coord_sign);
  if (up < 0 || up > 2 || front < 0 || front > 2 || coord < 0 || coord > 2 || up == front ||
      up == coord || front == coord) {
    return c;
  }
  const char* axes = "XYZ";
  *up_axis_name = std::string(up_sign < 0 ? "-" : "") + axes[up];
  Vec3d u = Vec3d::Zero(), f = Vec3d::Zero(), x = Vec3d::Zero();
  u[up] = up_sign < 0 ? -1 : 1;
  f[front] = front_sign < 0 ? -1 : 1;
  x[coord] = coord_sign < 0 ? -1 : 1;
  if (x.dot(u.cross(f)) < 0) x = u.cross(f);  // keep a rotation (no mirroring)
  c.row(0) = x.transpose();
  c.row(1) = u.transpose();
  c.row(2) = f.transpose();
  return c;
}

// Joint offsets, end sites and root positions must lie within kMaxMotionCoordinate file units: a
// huge (finite) offset would otherwise surface far from the file, e.g. as a camera path error.
void CheckMotionCoordinates(const Motion& motion) {
  auto check = [&](const Vec3d& p, const std::string& where) {
    if (!(p.cwiseAbs().maxCoeff() <= kMaxMotionCoordinate)) {
      throw InputError(motion.source, where,
                       fmt::format("({:g}, {:g}, {:g}) is outside the allowed [-{:g}, {:g}] file units", p.x(), p.y(),
                                   p.z(), kMaxMotionCoordinate, kMaxMotionCoordinate));
    }
  };
  const Skeleton& skeleton = motion.skeleton;
  for (size_t j = 0; j < skeleton.rest_offsets.size(); ++j) {
    check(skeleton.rest_offsets[j], fmt::format("offset of joint '{}'", skeleton.joint_names[j]));
    if (j < motion.end_sites.size()) check(motion.end_sites[j], fmt::format("end site of joint '{}'", skeleton.joint_names[j]));
  }
  for (size_t f = 0; f < motion.frames.size(); ++f) {
    check(motion.frames[f].root_translation, fmt::format("frame {}: root position", f));
  }
}

}  // namespace

Motion ImportMotion(const MotionImportOptions& options, const std::filesystem::path& path) {
  options.Check();
  const std::string source = path.string();
  std::string ext = ToLower(path.extension().string());
  std::string format;
  if (ext == ".bvh") format = "bvh";
  else if (ext == ".fbx") format = "fbx";
  else if (ext == ".gltf" || ext == ".glb") format = "gltf";
  else throw InputError(source, "", "unsupported motion format '" + ext + "' (expected .bvh, .fbx, .gltf or .glb)");
  CheckInputFile(path);

  Assimp::Importer importer;
  importer.SetPropertyBool(AI_CONFIG_IMPORT_NO_SKELETON_MESHES, true);
  importer.SetPropertyBool(AI_CONFIG_IMPORT_FBX_PRESERVE_PIVOTS, false);
  const aiScene* scene = nullptr;
  BvhHeader bvh;
  if (format == "bvh") {
    const std::string text = ReadFileToString(path);
    bvh = ValidateBvh(text, source);
    scene = importer.ReadFileFromMemory(text.data(), text.size(), 0, "bvh");
  } else {
    scene = importer.ReadFile(source, 0);
  }
  if (scene == nullptr) {
    throw InputError(source, "", std::string("Assimp could not import the file: ") + importer.GetErrorString());
  }
  if (scene->mNumAnimations == 0) throw InputError(source, "", "the file holds no animation");
  if (options.animation_index >= static_cast<int>(scene->mNumAnimations)) {
    std::vector<std::string> names;
    for (unsigned a = 0; a < scene->mNumAnimations; ++a) {
      names.push_back(fmt::format("{}: '{}'", a, scene->mAnimations[a]->mName.C_Str()));
    }
    throw InputError(source, "", fmt::format("animation index {} out of range (the file has: {})",
                                             options.animation_index, JoinNames(names)));
  }
  const aiAnimation& anim = *scene->mAnimations[options.animation_index];

  Motion motion;
  motion.source = source;
  motion.format = format;
  const Mat3d up_conversion = UpAxisConversion(options, *scene, format, &motion.up_axis);
  if (bvh.extra_frame_lines > 0) {
    motion.notes.push_back(fmt::format("{} frame line{} after the declared 'Frames: {}' ignored", bvh.extra_frame_lines,
                                       bvh.extra_frame_lines == 1 ? "" : "s", bvh.num_frames));
  }

  // --- Which nodes are animated; helper channels count for the joint they belong to.
  NodeTable table;
  Flatten(scene->mRootNode, -1, &table);
  const int num_nodes = static_cast<int>(table.nodes.size());
  std::vector<const aiNodeAnim*> channel(num_nodes, nullptr);
  std::vector<bool> animated(num_nodes, false);
  std::vector<std::string> dropped;
  for (unsigned c = 0; c < anim.mNumChannels; ++c) {
    const aiNodeAnim* ch = anim.mChannels[c];
    const std::string name = ch->mNodeName.C_Str();
    auto it = table.by_name.find(name);
    if (it == table.by_name.end()) {
      dropped.push_back(name);
      continue;
    }
    channel[it->second] = ch;
    if (IsHelperNode(name)) {
      auto owner = table.by_name.find(name.substr(0, name.find("_$AssimpFbx$")));
      if (owner != table.by_name.end()) animated[owner->second] = true;
    } else if (!IsEndSiteNode(name)) {
      animated[it->second] = true;
    }
  }
  if (!dropped.empty()) {
    motion.notes.push_back("channels for unknown nodes dropped: " + JoinNames(dropped));
  }

  // --- The top-most animated node with the most animated nodes below it is the skeleton root.
  std::vector<int> animated_below(num_nodes, 0);
  for (int n = num_nodes - 1; n >= 0; --n) {
    if (animated[n]) ++animated_below[n];
    if (table.parents[n] >= 0) animated_below[table.parents[n]] += animated_below[n];
  }
  auto has_animated_ancestor = [&](int n) {
    for (int p = table.parents[n]; p >= 0; p = table.parents[p]) {
      if (animated[p]) return true;
    }
    return false;
  };
  int root = -1;
  int tops = 0;
  for (int n = 0; n < num_nodes; ++n) {
    if (!animated[n] || has_animated_ancestor(n)) continue;
    ++tops;
    if (root < 0 || animated_below[n] > animated_below[root]) root = n;
  }
  if (root < 0) throw InputError(source, "", "the animation moves no node of the scene");
  if (tops > 1) {
    motion.notes.push_back(fmt::format("{} separate animated hierarchies; kept the one under '{}' "
                                       "({} animated nodes)", tops, table.nodes[root]->mName.C_Str(),
                                       animated_below[root]));
  }

  // --- Joints: nodes of root's subtree (preorder, parents first) that are neither helpers nor end
  // sites and have an animated node at or below them. `subtree` lists every node of the subtree.
  std::vector<int> subtree;  // node indices, preorder
  std::vector<int> local_parent;
  std::vector<int> joint_of_node(num_nodes, -1);
  {
    std::vector<int> in_subtree(num_nodes, -1);
    for (int n = root; n < num_nodes; ++n) {
      // Preorder: the subtree is contiguous from the root on.
      if (n != root && (table.parents[n] < 0 || in_subtree[table.parents[n]] < 0)) break;
      in_subtree[n] = static_cast<int>(subtree.size());
      local_parent.push_back(n == root ? -1 : in_subtree[table.parents[n]]);
      subtree.push_back(n);
    }
  }
  std::vector<int> joint_nodes;  // subtree positions of joints
  for (size_t k = 0; k < subtree.size(); ++k) {
    const int n = subtree[k];
    const std::string name = table.nodes[n]->mName.C_Str();
    if (IsHelperNode(name) || IsEndSiteNode(name) || animated_below[n] == 0) continue;
    joint_of_node[n] = static_cast<int>(joint_nodes.size());
    joint_nodes.push_back(static_cast<int>(k));
  }
  const int num_joints = static_cast<int>(joint_nodes.size());
  Skeleton& skeleton = motion.skeleton;
  for (int j = 0; j < num_joints; ++j) {
    const int n = subtree[joint_nodes[j]];
    skeleton.joint_names.push_back(table.nodes[n]->mName.C_Str());
    int p = table.parents[n];
    while (p >= 0 && p != table.parents[root] && joint_of_node[p] < 0) p = table.parents[p];
    skeleton.parents.push_back(j == 0 ? -1 : joint_of_node[p]);
  }

  // Static world transform above the root (with the up-axis conversion).
  Mat4d above_root = Mat4d::Identity();
  above_root.topLeftCorner<3, 3>() = up_conversion;
  {
    std::vector<Mat4d> chain;
    for (int p = table.parents[root]; p >= 0; p = table.parents[p]) {
      chain.push_back(ToEigen(table.nodes[p]->mTransformation));
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) above_root = above_root * *it;
  }

  // BVH root: Assimp's position keys lack the ROOT OFFSET.
  Vec3d root_key_offset = Vec3d::Zero();
  if (format == "bvh" && options.bvh_root_offset == BvhRootOffset::kAdd && !bvh.joints.empty()) {
    bool has_position = false;
    for (const std::string& c : bvh.joints[0].channels) has_position |= c.find("position") != std::string::npos;
    if (has_position) root_key_offset = bvh.joints[0].offset;
  }

  // Local transform of subtree node k at tick t (nullopt tick = static rest transform).
  auto local_at = [&](size_t k, const double* tick) -> Mat4d {
    const int n = subtree[k];
    const aiNodeAnim* ch = channel[n];
    if (tick == nullptr || ch == nullptr) return ToEigen(table.nodes[n]->mTransformation);
    Vec3d t = SampleVector(ch->mPositionKeys, ch->mNumPositionKeys, *tick);
    if (n == root) t += root_key_offset;
    const Quatd r = SampleRotation(ch->mRotationKeys, ch->mNumRotationKeys, *tick);
    const Vec3d s = ch->mNumScalingKeys ? SampleVector(ch->mScalingKeys, ch->mNumScalingKeys, *tick)
                                        : Vec3d::Ones();
    Mat4d m = Mat4d::Identity();
    m.topLeftCorner<3, 3>() = r.toRotationMatrix() * s.asDiagonal();
    m.topRightCorner<3, 1>() = t;
    return m;
  };
  // World rotations and positions of the joints.
  auto joints_at = [&](const double* tick, std::vector<Quatd>* rotations, std::vector<Vec3d>* positions) {
    std::vector<Mat4d> world(subtree.size());
    for (size_t k = 0; k < subtree.size(); ++k) {
      const Mat4d local = local_at(k, tick);
      world[k] = local_parent[k] < 0 ? Mat4d(above_root * local) : Mat4d(world[local_parent[k]] * local);
    }
    rotations->resize(num_joints);
    positions->resize(num_joints);
    for (int j = 0; j < num_joints; ++j) {
      const Mat4d& w = world[joint_nodes[j]];
      (*rotations)[j] = RotationOf(w.topLeftCorner<3, 3>());
      (*positions)[j] = w.topRightCorner<3, 1>();
    }
    return world;
  };

  // --- Rest pose from the static transforms.
  std::vector<Quatd> rest_rot;
  std::vector<Vec3d> rest_pos;
  const std::vector<Mat4d> rest_world = joints_at(nullptr, &rest_rot, &rest_pos);
  for (int j = 0; j < num_joints; ++j) {
    const int p = skeleton.parents[j];
    if (p < 0) {
      skeleton.rest_offsets.push_back(rest_pos[j]);
      skeleton.rest_rotations.push_back(rest_rot[j]);
    } else {
      skeleton.rest_offsets.push_back(rest_rot[p].inverse() * (rest_pos[j] - rest_pos[p]));
      skeleton.rest_rotations.push_back((rest_rot[p].inverse() * rest_rot[j]).normalized());
    }
  }
  skeleton.Validate();

  // End sites: a childless end-site node directly below a joint.
  motion.end_sites.assign(num_joints, Vec3d::Zero());
  for (size_t k = 0; k < subtree.size(); ++k) {
    const aiNode* node = table.nodes[subtree[k]];
    if (local_parent[k] < 0 || node->mNumChildren > 0 || !IsEndSiteNode(node->mName.C_Str())) continue;
    const int j = joint_of_node[subtree[local_parent[k]]];
    if (j < 0) continue;
    const Vec3d tail = rest_world[k].topRightCorner<3, 1>();
    motion.end_sites[j] = rest_rot[j].inverse() * (tail - rest_pos[j]);
  }

  // Animated translations of inner joints are not representable: say so.
  {
    std::vector<std::string> moved;
    for (int j = 1; j < num_joints; ++j) {
      const int n = subtree[joint_nodes[j]];
      const aiNodeAnim* ch = channel[n];
      if (ch == nullptr) continue;
      const Vec3d rest_t = ToEigen(table.nodes[n]->mTransformation).topRightCorner<3, 1>();
      for (unsigned k = 0; k < ch->mNumPositionKeys; ++k) {
        if ((ToEigen(ch->mPositionKeys[k].mValue) - rest_t).norm() > 1e-4 * (1.0 + rest_t.norm())) {
          moved.push_back(skeleton.joint_names[j]);
          break;
        }
      }
    }
    if (!moved.empty()) {
      motion.notes.push_back("animated translations of inner joints ignored (fixed bone lengths): " +
                             JoinNames(moved));
    }
  }

  // --- Frame rate and frame times (in ticks).
  double tps = anim.mTicksPerSecond > 0 ? anim.mTicksPerSecond : 25.0;  // Assimp's default
  double first_tick = 1e300, last_tick = -1e300, min_dt = 1e300;
  for (unsigned c = 0; c < anim.mNumChannels; ++c) {
    const aiNodeAnim* ch = anim.mChannels[c];
    auto scan = [&](auto* keys, unsigned n) {
      for (unsigned k = 0; k < n; ++k) {
        first_tick = std::min(first_tick, keys[k].mTime);
        last_tick = std::max(last_tick, keys[k].mTime);
        if (k > 0 && keys[k].mTime - keys[k - 1].mTime > 1e-9) {
          min_dt = std::min(min_dt, keys[k].mTime - keys[k - 1].mTime);
        }
      }
    };
    scan(ch->mPositionKeys, ch->mNumPositionKeys);
    scan(ch->mRotationKeys, ch->mNumRotationKeys);
    scan(ch->mScalingKeys, ch->mNumScalingKeys);
  }
  if (first_tick > last_tick) first_tick = last_tick = 0;
  double file_fps;
  if (format == "bvh") {
    file_fps = 1.0 / bvh.frame_time_s;
  } else if (format == "fbx") {
    file_fps = tps;  // Assimp's FBX keys are in frames
  } else if (min_dt < 1e300) {
    file_fps = tps / min_dt;
  } else {
    file_fps = 30.0;
    motion.notes.push_back("a single key per channel: frame rate set to 30 fps");
  }
  motion.fps = SnapFps(options.sample_fps > 0 ? options.sample_fps : file_fps);
  int num_frames;
  if (format == "bvh" && options.sample_fps == 0) {
    num_frames = bvh.num_frames;
  } else {
    const double span_s = (last_tick - first_tick) / tps;
    const double frames = std::floor(span_s * motion.fps + 1e-6) + 1;
    if (!(frames <= kMaxMotionFrames)) {
      throw InputError(source, "animation",
                       fmt::format("{:g} s at {:g} fps is {:g} frames, more than the allowed {}", span_s, motion.fps,
                                   frames, kMaxMotionFrames));
    }
    num_frames = static_cast<int>(frames);
  }
  const double ticks_per_frame = format == "bvh" && options.sample_fps == 0 ? 1.0 : tps / motion.fps;

  // --- Sample every frame.
  motion.frames.resize(num_frames);
  ParallelFor(num_frames, [&](int64_t f) {
    const double tick = first_tick + static_cast<double>(f) * ticks_per_frame;
    std::vector<Quatd> rot;
    std::vector<Vec3d> pos;
    joints_at(&tick, &rot, &pos);
    motion.frames[f] = PoseFromWorldRotations(skeleton, rot, pos[0]);
  }, 16);

  // --- Unit hint.
  if (format == "bvh") {
    // The cgspeed CMU conversions use 1/0.45 inch: a cgspeed naming (cmu_mb, cmu_3dsmax) that
    // knows at least three quarters of the names is taken as cgspeed data. (The 19-joint
    // MakeHuman clips use another unit: legs of ~36 units.)
    auto cgspeed = [](const std::string& name) { return name == "cmu_mb" || name == "cmu_3dsmax"; };
    if (const auto detected = DetectJointConvention(skeleton.joint_names)) {
      if (cgspeed(*detected)) motion.unit_hint_m = 0.0254 / 0.45;
    } else {
      for (const JointConvention& c : KnownJointConventions()) {
        if (!cgspeed(c.name)) continue;
        int known = 0;
        for (const std::string& n : skeleton.joint_names) known += c.to_hub.count(n) ? 1 : 0;
        if (4 * known >= 3 * num_joints) motion.unit_hint_m = 0.0254 / 0.45;
      }
    }
  } else if (format == "fbx") {
    double cm_per_unit = 0;
    if (scene->mMetaData && scene->mMetaData->Get("UnitScaleFactor", cm_per_unit) && cm_per_unit > 0) {
      motion.unit_hint_m = 0.01 * cm_per_unit;
    } else {
      float f = 0;
      if (scene->mMetaData && scene->mMetaData->Get("UnitScaleFactor", f) && f > 0) motion.unit_hint_m = 0.01 * f;
    }
  } else {
    motion.unit_hint_m = 1.0;  // glTF is in metres
  }
  CheckMotionCoordinates(motion);
  ValidateMotion(motion);
  VBC_LOG_DEBUG("imported {}: {} joints, {} frames at {} fps", source, num_joints, num_frames, motion.fps);
  return motion;
}

}  // namespace vbc
