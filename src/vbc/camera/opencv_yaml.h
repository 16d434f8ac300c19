// vbc's reader of the YAML that OpenCV's cv::FileStorage writes, for calibrations (EasyMocap's
// intri.yml / extri.yml). OpenCV 4.6's own YAML parser loops without end on some malformed files
// (three fuzz findings, kept in fuzz/regressions/cameras_easymocap/), so no OpenCV parser reads
// user input: this reader takes the subset OpenCV writes and refuses anything else with an
// InputError naming the file, the line and what was expected.
//
// The subset: one document holding one top-level mapping.
//   %YAML:1.0                 a directive ("%YAML:1.x" or "%YAML 1.x"), only before the content
//   ---                       the document's start (optional); "..." ends it. Alone on their line.
//   # comment                 on a line of its own, or after a blank at the end of a value
//   key: scalar               a number or a string: plain, "double-quoted" (\ escapes) or
//                             'single-quoted' ('' for a quote), on one line
//   key: [ a, "b",            a flow list of scalars, which may run on over lines
//          3 ]
//   key:                      a block list of scalars, every item at the same indentation
//      - a
//      - "b"
//   key: !!opencv-matrix      a matrix: rows, cols, dt and data, each once, in any order, at one
//      rows: 3                indentation deeper than the key; dt is one channel of u, c, w, s,
//      cols: 3                i, f or d; data is a flow list of exactly rows x cols numbers,
//      dt: d                  row-major (integers for u, c, w, s, i)
//      data: [ 1., 0., 0., 0., 1., 0.,
//          0., 0., 1. ]
// Keys are top-level, at column 1, unique; they begin with a letter, digit or '_' and hold
// letters, digits, '_', '-', '.' and inner spaces. Numbers take OpenCV's forms: integers (-12),
// reals (1., .5, 5.4586750356131006e+02), .Nan, .Inf, -.Inf; an unquoted scalar of another form is
// a string. Indentation is spaces (a tab there is an error); control characters other than tab
// and the CR of CR LF line ends are errors. Nothing nests deeper than a matrix's data list, and
// the reader makes one pass over the text, without recursion, in time linear in its size.
// Limits (util/limits.h, docs/formats.md "Limits"): kMaxYamlFileBytes per file, kMaxYamlValues
// scalars in one file, kMaxYamlMatrixValues entries in one matrix.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace vbc {

// A number or a string.
struct YamlScalar {
  enum class Kind { kString, kInteger, kReal };
  Kind kind = Kind::kString;
  std::string text;     // the string (quotes removed, escapes resolved), or the number as written
  double number = 0;    // kInteger and kReal: the value (NaN and infinities for .Nan, .Inf)
  int64_t integer = 0;  // kInteger: the value (an integer beyond int64 is a kReal)
  int line = 0;         // 1-based line in the file

  bool IsNumber() const { return kind != Kind::kString; }
};

// An !!opencv-matrix.
struct YamlMatrix {
  int rows = 0;
  int cols = 0;
  char depth = 'd';          // dt: u, c, w, s, i, f or d
  std::vector<double> data;  // rows x cols values, row-major
};

// The value of a top-level key.
struct YamlValue {
  enum class Kind { kScalar, kList, kMatrix };
  Kind kind = Kind::kScalar;
  int line = 0;                  // the key's line
  YamlScalar scalar;             // kScalar
  std::vector<YamlScalar> list;  // kList: a flow or block list
  YamlMatrix matrix;             // kMatrix
};

// A parsed file: its top-level keys and their values.
struct YamlDocument {
  std::string source;                                    // the file, for error messages
  std::vector<std::string> keys;                         // in file order
  std::map<std::string, YamlValue, std::less<>> values;  // by key

  // The value of `key`, or nullptr when the file lacks it.
  const YamlValue* Find(std::string_view key) const;
};

// Parses `text` (the contents of `source`); throws InputError naming `source`, the line and what
// was expected when the text is not in the subset above or exceeds a limit.
YamlDocument ParseOpenCvYaml(std::string_view text, const std::string& source);

// Reads and parses a file (a regular file of at most kMaxYamlFileBytes).
YamlDocument ReadOpenCvYaml(const std::filesystem::path& path);

}  // namespace vbc
