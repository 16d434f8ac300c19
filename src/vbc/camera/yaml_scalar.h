// The pieces of a line of OpenCV YAML (opencv_yaml.h) below its structure: blanks, comments and
// scalars: "double-quoted" (escapes \" \' \\ \/ \n \t \r), 'single-quoted' ('' for a quote) and
// plain, the last read as a number when it has one of OpenCV's number forms:
//   integer  [+-]digits                                   (3, -12)
//   real     [+-](digits[.digits*] | .digits)[(e|E)[+-]digits], with a '.' or an exponent
//            (1., .5, 5.4586750356131006e+02, 1e-5); beyond a double's range is an error, below
//            it is zero
//   special  .Nan .NaN .nan .NAN, [+-].Inf .inf .INF
// Everything is on one line: a quoted string that does not close on its line is an error.
#pragma once

#include <string>
#include <string_view>

#include "vbc/camera/opencv_yaml.h"

namespace vbc {

inline bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// `s` without leading and trailing blanks.
std::string_view TrimBlanks(std::string_view s);

// True when `s` holds only blanks, perhaps followed by a comment ('#' ...).
bool IsEmptyOrComment(std::string_view s);

// The start of `s` (at most 40 characters, then "..."), to quote in an error message.
std::string Excerpt(std::string_view s);

// Where a scalar stands: a block value (ends at a comment or the line's end) or an item of a flow
// list (ends also at ',' or ']').
enum class ScalarContext { kBlock, kFlow };

// Reads the scalar at the start of *rest (which starts with neither a blank nor a comment) and
// leaves *rest after it. Throws InputError naming `source` and `line` for a form outside the
// subset (a nested list or mapping, a tag, an anchor, a block scalar, an unclosed quote, an unknown
// escape, a number beyond a double's range).
YamlScalar ParseYamlScalar(std::string_view* rest, ScalarContext context, const std::string& source,
                           int line);

}  // namespace vbc
