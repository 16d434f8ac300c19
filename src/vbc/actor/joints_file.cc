#include "vbc/actor/joints_file.h"

#include <cmath>
#include <limits>
#include <map>

#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"

namespace vbc {

namespace {

Vec3d ReadVec3(const Json& j, const std::string& key, const std::string& source,
               const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) {
    throw InputError(source, where, "'" + key + "' must be an array of 3 numbers");
  }
  Vec3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[key][k].is_number()) throw InputError(source, where, "'" + key + "' must hold numbers");
    v[k] = j[key][k].get<double>();
  }
  if (!v.allFinite()) throw InputError(source, where, "'" + key + "' is not finite");
  return v;
}

}  // namespace

JointsFile ReadJointsFile(const std::filesystem::path& path) {
  const std::string source = path.string();
  const Json json = ReadJsonFile(path);
  if (!json.is_object() || !json.contains("joints") || !json["joints"].is_array() ||
      json["joints"].empty()) {
    throw InputError(source, "", "expected an object with a non-empty 'joints' array");
  }
  JointsFile out;
  out.convention = GetJsonFieldOr<std::string>(json, "convention", "", source);
  std::map<std::string, int> index;
  Skeleton& s = out.skeleton;
  for (size_t i = 0; i < json["joints"].size(); ++i) {
    const Json& j = json["joints"][i];
    const std::string where = "joint #" + std::to_string(i);
    if (!j.is_object() || !j.contains("name") || !j["name"].is_string()) {
      throw InputError(source, where, "needs a string 'name'");
    }
    const std::string name = j["name"];
    const std::string parent = GetJsonFieldOr<std::string>(j, "parent", "", source);
    const std::string at = "joint '" + name + "'";
    if (index.count(name)) throw InputError(source, at, "listed twice");
    const Vec3d head = ReadVec3(j, "head", source, at);
    int parent_index = -1;
    if (!parent.empty()) {
      auto it = index.find(parent);
      if (it == index.end()) throw InputError(source, at, "parent '" + parent + "' is not listed before it");
      parent_index = it->second;
    } else if (!s.joint_names.empty()) {
      throw InputError(source, at, "a second root (only the first joint may have no parent)");
    }
    index[name] = s.num_joints();
    s.joint_names.push_back(name);
    s.parents.push_back(parent_index);
    s.rest_offsets.push_back(parent_index < 0 ? head : Vec3d(head - out.heads_in_world[parent_index]));
    s.rest_rotations.push_back(Quatd::Identity());
    out.heads_in_world.push_back(head);
    out.tails_in_world.push_back(j.contains("tail") ? ReadVec3(j, "tail", source, at)
                                                    : Vec3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  }
  if (s.parents[0] != -1) throw InputError(source, "joint #0", "the first joint must be the root");
  return out;
}

}  // namespace vbc
