#include "vbc/motion/joint_map.h"

#include <set>

#include "vbc/body/joint_names.h"
#include "vbc/util/json_io.h"
#include "vbc/util/strings.h"

namespace vbc {

std::map<std::string, std::string> ReadJointMap(const std::filesystem::path& path) {
  const Json json = ReadJsonFile(path);
  const std::string source = path.string();
  if (!json.is_object()) {
    throw InputError(source, "", "a joint map must be a JSON object {\"joint\": \"HubName\" or \"\"}");
  }
  const std::set<std::string> hub(HubJointNames().begin(), HubJointNames().end());
  std::map<std::string, std::string> map;
  for (const auto& [name, value] : json.items()) {
    if (!value.is_string()) {
      throw InputError(source, "entry '" + name + "'",
                       "value must be a hub joint name or \"\", found " + value.dump());
    }
    const std::string hub_name = value.get<std::string>();
    if (!hub_name.empty() && !hub.count(hub_name)) {
      throw InputError(source, "entry '" + name + "'",
                       "'" + hub_name + "' is not a hub joint name (expected one of: " +
                           JoinNames(HubJointNames()) + ", or \"\" to ignore)");
    }
    map[name] = hub_name;
  }
  return map;
}

}  // namespace vbc
