#include "vbc/camera/yaml_lines.h"

#include <fmt/format.h>

#include <algorithm>
#include <string_view>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

// `key:` followed by a blank or the line's end, with a key that is not empty (a plain word or a
// quoted string).
bool IsMappingLine(std::string_view line) {
  size_t key_end = 0;
  if (line.front() == '"' || line.front() == '\'') {
    key_end = line.find(line.front(), 1);
    if (key_end == std::string_view::npos) return false;
    ++key_end;
  } else {
    key_end = line.find(':');
    if (key_end == 0 || key_end == std::string_view::npos) return false;
  }
  if (key_end >= line.size() || line[key_end] != ':') return false;
  return key_end + 1 == line.size() || line[key_end + 1] == ' ' || line[key_end + 1] == '\t' ||
         line[key_end + 1] == '\r';
}

// The change of flow-collection depth along a line, quotes and comments aside.
int DepthChange(std::string_view line) {
  int depth = 0;
  char quote = 0;
  for (char c : line) {
    if (quote) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '#') {
      break;
    } else if (c == '[' || c == '{') {
      ++depth;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return depth;
}

// A document marker ("---" or "...") alone on its line, or "---" before a blank or a comment.
bool IsDocumentMarker(std::string_view line) {
  const std::string_view marker = line.substr(0, 3);
  if (marker != "---" && marker != "...") return false;
  const std::string_view rest = line.substr(3);
  const size_t next = rest.find_first_not_of(" \t\r");
  return next == std::string_view::npos || rest[next] == '#' || (marker == "---" && next > 0);
}

}  // namespace

void CheckYamlLines(const std::string& text, const std::string& source) {
  for (size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f)
      throw InputError(source, fmt::format("byte {}", i),
                       fmt::format("a control character (0x{:02x}): not a YAML text file", c));
  }
  int depth = 0;  // of the flow collections open at the start of a line
  size_t begin = 0;
  for (int number = 1; begin <= text.size(); ++number) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;
    line.remove_prefix(first);
    const bool continuation = depth > 0;
    depth = std::max(0, depth + DepthChange(line));
    if (continuation || line.front() == '#' || line.front() == '%' || IsDocumentMarker(line) || line == "-" ||
        line.substr(0, 2) == "- " || IsMappingLine(line))
      continue;
    throw InputError(source, fmt::format("line {}", number),
                     fmt::format("'{}' is not a YAML line OpenCV reads here (key: value, - item, or "
                                 "the rest of a [...] list expected)",
                                 line.substr(0, 40)));
  }
}

}  // namespace vbc
