// A line check of the YAML that OpenCV's FileStorage reads, before it reads it. OpenCV 4.6's YAML
// parser loops without end on some malformed files (a 40-byte one: a fuzz finding, kept in
// fuzz/regressions/cameras_easymocap/; another is a "...-" line), so a calibration YAML must be made
// of the lines OpenCV and EasyMocap write: directives (%YAML:1.0), document markers alone on their
// line ("---", "..."), comments, blank lines,
// `key: value` or `key:` lines, `- item` lines, and the continuation lines of a flow collection
// ([...] or {...}) opened on an earlier line.
#pragma once

#include <string>

namespace vbc {

// Throws InputError naming `source` and the first line that is none of the above, or the first
// control character (a NUL in a third file that hung OpenCV's parser).
void CheckYamlLines(const std::string& text, const std::string& source);

}  // namespace vbc
