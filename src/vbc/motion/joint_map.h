// Joint maps: JSON files {"SourceJointName": "HubName", "Other": ""} telling retargeting which
// hub joint (joint_names.h) a joint is, or ("") that it has none and is ignored.
#pragma once

#include <filesystem>
#include <map>
#include <string>

namespace vbc {

// Reads a joint map; InputError names the file and the bad entry (not an object, a value that is
// not a string, a hub name that does not exist).
std::map<std::string, std::string> ReadJointMap(const std::filesystem::path& path);

}  // namespace vbc
