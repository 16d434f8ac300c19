// Small string helpers.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace vbc {

std::vector<std::string> SplitString(std::string_view s, char delimiter);
std::string ToLower(std::string_view s);
std::string Trim(std::string_view s);
// "a, b, c" from a list of names (for error messages listing names).
std::string JoinNames(const std::vector<std::string>& names, std::string_view separator = ", ");

}  // namespace vbc
