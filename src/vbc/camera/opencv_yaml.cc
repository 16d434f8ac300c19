#include "vbc/camera/opencv_yaml.h"

#include <fmt/format.h>

#include <optional>

#include "vbc/camera/yaml_scalar.h"
#include "vbc/util/exception.h"
#include "vbc/util/file_read.h"
#include "vbc/util/limits.h"

namespace vbc {

namespace {

// One line of the text: where its content begins and what it holds.
struct Line {
  int number = 0;            // 1-based
  int indent = 0;            // spaces before the content
  std::string_view content;  // after the indentation, without the line end
};

// A directive vbc reads: "%YAML:1.x" or "%YAML 1.x", perhaps with a comment.
bool IsYamlDirective(std::string_view content) {
  if (content.substr(0, 5) != "%YAML" || content.size() < 8) return false;
  if (content[5] != ':' && content[5] != ' ') return false;
  if (content.substr(6, 2) != "1.") return false;
  size_t i = 8;
  while (i < content.size() && content[i] >= '0' && content[i] <= '9') ++i;
  return i > 8 && IsEmptyOrComment(content.substr(i));
}

// A document marker ("---" or "...") alone on its line, perhaps with a comment after a blank.
bool IsMarker(std::string_view content, std::string_view marker) {
  if (content.substr(0, 3) != marker) return false;
  const std::string_view rest = content.substr(3);
  return rest.empty() || (IsBlank(rest[0]) && IsEmptyOrComment(rest));
}

// A block list item: "-" alone or before a blank.
bool IsItem(std::string_view content) {
  return content[0] == '-' && (content.size() == 1 || IsBlank(content[1]));
}

bool IsKeyStart(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool IsKeyChar(char c) { return IsKeyStart(c) || c == '-' || c == '.' || c == ' '; }

// Splits "key: rest" (or "key:" at the line's end); false when the content has another form.
bool SplitKey(std::string_view content, std::string* key, std::string_view* rest) {
  if (content.empty() || !IsKeyStart(content[0])) return false;
  size_t i = 0;
  while (i < content.size() && IsKeyChar(content[i])) ++i;
  if (i == content.size() || content[i] != ':') return false;
  if (i + 1 < content.size() && !IsBlank(content[i + 1])) return false;
  *key = std::string(TrimBlanks(content.substr(0, i)));
  *rest = TrimBlanks(content.substr(i + 1));
  return true;
}

// A matrix's dt: one channel of OpenCV's depths (an optional channel count of 1 before it).
char ParseMatrixDepth(const YamlScalar& dt, const std::string& name, const std::string& source) {
  std::string_view text = dt.text;
  if (text.size() == 2 && text[0] == '1') text.remove_prefix(1);
  if (text.size() == 1 && std::string_view("ucwsifd").find(text[0]) != std::string_view::npos)
    return text[0];
  const bool channels = text.size() >= 2 && text[0] >= '2' && text[0] <= '9';
  throw InputError(source, fmt::format("line {}", dt.line),
                   fmt::format("'dt: {}' in {}: {}", Excerpt(dt.text), name,
                               channels ? "a matrix of one channel expected"
                                        : "one of u, c, w, s, i, f, d expected"));
}

// A matrix's data as numbers: integers for the integer depths (u, c, w, s, i), and for f the
// float nearest the number written, as OpenCV reads it.
std::vector<double> MatrixEntries(const std::vector<YamlScalar>& data, char depth,
                                  const std::string& name, const std::string& source) {
  const bool integers = std::string_view("ucwsi").find(depth) != std::string_view::npos;
  std::vector<double> entries;
  entries.reserve(data.size());
  for (const YamlScalar& v : data) {
    if (!v.IsNumber() || (integers && v.kind != YamlScalar::Kind::kInteger))
      throw InputError(
          source, fmt::format("line {}", v.line),
          fmt::format("'{}' in the data of {}: {} expected", Excerpt(v.text), name,
                      integers ? fmt::format("an integer (dt: {})", depth) : "a number"));
    entries.push_back(depth == 'f' ? static_cast<double>(static_cast<float>(v.number)) : v.number);
  }
  return entries;
}

constexpr char kTopLevelForms[] =
    "'key: value', 'key: [list]', 'key:' with '- item' lines below, or 'key: !!opencv-matrix' "
    "expected";

// One pass over the text, line by line; a flow list reads on over lines until its ']'.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") text_.remove_prefix(3);  // a UTF-8 byte order mark
    document_.source = source;
  }

  YamlDocument Parse();

 private:
  [[noreturn]] void Fail(int line, const std::string& problem) const {
    throw InputError(source_, fmt::format("line {}", line), problem);
  }

  bool NextLine(Line* line);
  bool NextContentLine(Line* line);
  void PushBack(const Line& line) { pushed_back_ = line; }
  void ExpectLineEnd(std::string_view rest, int line, const std::string& after) const;

  void ParseEntry(const Line& line);
  YamlValue ParseBlockList(const Line& key_line, const std::string& key);
  YamlValue ParseMatrix(const Line& key_line, const std::string& key);
  std::vector<YamlScalar> ParseFlowList(int* line_number, std::string_view* rest, int64_t max_items,
                                        const std::string& what);
  YamlScalar ParseScalarCounted(std::string_view* rest, int line, ScalarContext context);

  std::string_view text_;
  const std::string& source_;
  size_t next_ = 0;  // offset of the next line
  int line_number_ = 0;
  std::optional<Line> pushed_back_;
  int64_t values_ = 0;  // scalars read so far
  YamlDocument document_;
};

// Reads the next line, refusing control characters and tabs in the indentation.
bool Parser::NextLine(Line* line) {
  if (next_ >= text_.size()) return false;
  size_t end = text_.find('\n', next_);
  if (end == std::string_view::npos) end = text_.size();
  std::string_view raw = text_.substr(next_, end - next_);
  next_ = end + 1;
  ++line_number_;
  if (!raw.empty() && raw.back() == '\r') raw.remove_suffix(1);
  for (size_t i = 0; i < raw.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(raw[i]);
    if ((c < 0x20 && c != '\t') || c == 0x7f)
      Fail(line_number_,
           fmt::format("a control character (0x{:02x}) at column {}: not a YAML text file", c,
                       i + 1));
  }
  size_t indent = 0;
  while (indent < raw.size() && raw[indent] == ' ') ++indent;
  if (indent < raw.size() && raw[indent] == '\t' && !TrimBlanks(raw).empty())
    Fail(line_number_,
         fmt::format("a tab in the indentation (column {}): YAML indents with spaces", indent + 1));
  line->number = line_number_;
  line->indent = static_cast<int>(indent);
  line->content = raw.substr(indent);
  return true;
}

// The next line that holds more than blanks or a comment (or the line pushed back).
bool Parser::NextContentLine(Line* line) {
  if (pushed_back_) {
    *line = *pushed_back_;
    pushed_back_.reset();
    return true;
  }
  while (NextLine(line))
    if (!IsEmptyOrComment(line->content)) return true;
  return false;
}

void Parser::ExpectLineEnd(std::string_view rest, int line, const std::string& after) const {
  if (!IsEmptyOrComment(rest))
    Fail(line, fmt::format("'{}' after {}: the end of the line or a comment expected",
                           Excerpt(TrimBlanks(rest)), after));
}

YamlScalar Parser::ParseScalarCounted(std::string_view* rest, int line, ScalarContext context) {
  if (++values_ > kMaxYamlValues)
    Fail(line, fmt::format("more than {} values in one file", kMaxYamlValues));
  return ParseYamlScalar(rest, context, source_, line);
}

YamlDocument Parser::Parse() {
  enum class Stage { kPreamble, kBody, kEnded };
  Stage stage = Stage::kPreamble;
  Line line;
  while (NextContentLine(&line)) {
    const std::string_view content = line.content;
    if (line.indent == 0 && content[0] == '%') {
      if (stage != Stage::kPreamble)
        Fail(line.number,
             fmt::format("directive '{}' after the document's start: directives come first",
                         Excerpt(content)));
      if (!IsYamlDirective(content))
        Fail(line.number, fmt::format("'{}' is not a directive vbc reads: '%YAML:1.0' expected",
                                      Excerpt(content)));
      continue;
    }
    if (line.indent == 0 && IsMarker(content, "---")) {
      if (stage != Stage::kPreamble)
        Fail(line.number, "a second document ('---'): a calibration file holds one");
      stage = Stage::kBody;
      continue;
    }
    if (line.indent == 0 && IsMarker(content, "...")) {
      stage = Stage::kEnded;
      continue;
    }
    if (stage == Stage::kEnded)
      Fail(line.number, fmt::format("'{}' after the document's end ('...'): only comments expected",
                                    Excerpt(content)));
    stage = Stage::kBody;
    ParseEntry(line);
  }
  return std::move(document_);
}

// A top-level "key: ..." and its value, which may take the lines after it.
void Parser::ParseEntry(const Line& line) {
  if (line.indent != 0)
    Fail(line.number, fmt::format("'{}' is indented by {}: a top-level entry at column 1 ({})",
                                  Excerpt(line.content), line.indent, kTopLevelForms));
  std::string key;
  std::string_view rest;
  if (!SplitKey(line.content, &key, &rest))
    Fail(line.number,
         fmt::format("'{}' is not a top-level entry: {}", Excerpt(line.content), kTopLevelForms));
  if (const auto it = document_.values.find(key); it != document_.values.end())
    Fail(line.number,
         fmt::format("key '{}' appears twice (first on line {})", key, it->second.line));

  YamlValue value;
  if (IsEmptyOrComment(rest)) {
    value = ParseBlockList(line, key);
  } else if (rest[0] == '[') {
    int end_line = line.number;
    value.kind = YamlValue::Kind::kList;
    value.list = ParseFlowList(&end_line, &rest, kMaxYamlValues, "'" + key + "'");
    ExpectLineEnd(rest, end_line, "the list '" + key + "'");
  } else if (rest[0] == '!') {
    const std::string_view tag = rest.substr(0, rest.find_first_of(" \t"));
    if (tag != "!!opencv-matrix")
      Fail(line.number, fmt::format("unknown tag '{}' on '{}': vbc reads '!!opencv-matrix' only",
                                    Excerpt(tag), key));
    ExpectLineEnd(rest.substr(tag.size()), line.number, "'!!opencv-matrix'");
    value = ParseMatrix(line, key);
  } else {
    value.kind = YamlValue::Kind::kScalar;
    value.scalar = ParseScalarCounted(&rest, line.number, ScalarContext::kBlock);
    ExpectLineEnd(rest, line.number, "the value of '" + key + "'");
  }
  value.line = line.number;
  document_.keys.push_back(key);
  document_.values.emplace(std::move(key), std::move(value));
}

// The "- item" lines after "key:", all at one indentation; ends before a line at column 1.
YamlValue Parser::ParseBlockList(const Line& key_line, const std::string& key) {
  YamlValue value;
  value.kind = YamlValue::Kind::kList;
  int item_indent = -1;
  Line line;
  while (NextContentLine(&line)) {
    if (!IsItem(line.content)) {
      if (item_indent < 0)
        Fail(key_line.number,
             fmt::format("'{}:' has no value: a value on its line or '- item' lines "
                         "below it expected (line {} is '{}')",
                         key, line.number, Excerpt(line.content)));
      if (line.indent == 0) {
        PushBack(line);
        break;
      }
      Fail(line.number,
           fmt::format("'{}' in the list '{}' (line {}): '- item' at column {} expected",
                       Excerpt(line.content), key, key_line.number, item_indent + 1));
    }
    if (item_indent < 0) item_indent = line.indent;
    if (line.indent != item_indent)
      Fail(line.number,
           fmt::format("a list item at column {}; the items of '{}' (line {}) are at column {}",
                       line.indent + 1, key, key_line.number, item_indent + 1));
    std::string_view rest = TrimBlanks(line.content.substr(1));
    if (IsEmptyOrComment(rest))
      Fail(line.number,
           fmt::format("an empty item in the list '{}': a value after '-' expected", key));
    value.list.push_back(ParseScalarCounted(&rest, line.number, ScalarContext::kBlock));
    ExpectLineEnd(rest, line.number, "an item of the list '" + key + "'");
  }
  if (item_indent < 0)
    Fail(key_line.number, fmt::format("'{}:' has no value and no '- item' lines follow it", key));
  return value;
}

// The "[ a, b, ... ]" starting at *rest (its '['), perhaps running on over the next lines; leaves
// *rest after the ']' and *line_number at the line holding it.
std::vector<YamlScalar> Parser::ParseFlowList(int* line_number, std::string_view* rest,
                                              int64_t max_items, const std::string& what) {
  const int open_line = *line_number;
  std::vector<YamlScalar> items;
  std::string_view s = rest->substr(1);
  bool expect_item = true;  // after '[' or ','
  while (true) {
    s = TrimBlanks(s);
    if (s.empty() || s[0] == '#') {  // the line ends (perhaps in a comment): read on
      Line line;
      if (!NextLine(&line))
        Fail(open_line, fmt::format("the list {} opened on this line is not closed: ']' expected "
                                    "before the end of the file",
                                    what));
      *line_number = line.number;
      s = line.content;
      continue;
    }
    if (s[0] == ']') {
      if (expect_item && !items.empty())
        Fail(*line_number,
             fmt::format("']' right after ',' in the list {} (opened on line {}): a value expected",
                         what, open_line));
      *rest = s.substr(1);
      return items;
    }
    if (s[0] == ',') {
      if (expect_item)
        Fail(*line_number,
             fmt::format("',' without a value before it in the list {} (opened on line {})", what,
                         open_line));
      expect_item = true;
      s.remove_prefix(1);
      continue;
    }
    if (!expect_item)
      Fail(*line_number, fmt::format("'{}' in the list {} (opened on line {}): ',' or ']' expected",
                                     Excerpt(s), what, open_line));
    if (static_cast<int64_t>(items.size()) >= max_items)
      Fail(*line_number, fmt::format("the list {} (opened on line {}) holds more than {} values",
                                     what, open_line, max_items));
    items.push_back(ParseScalarCounted(&s, *line_number, ScalarContext::kFlow));
    expect_item = false;
  }
}

// The fields of "key: !!opencv-matrix", indented below it.
YamlValue Parser::ParseMatrix(const Line& key_line, const std::string& key) {
  const std::string matrix = fmt::format("the matrix '{}'", key);  // for errors on its own line
  const std::string name = fmt::format("{} (line {})", matrix, key_line.number);
  std::optional<int64_t> rows, cols;
  std::optional<char> depth;
  std::optional<std::vector<YamlScalar>> data;
  int data_line = 0, field_indent = -1;
  Line line;
  while (NextContentLine(&line)) {
    if (line.indent == 0) {
      PushBack(line);
      break;
    }
    if (field_indent < 0) field_indent = line.indent;
    if (line.indent != field_indent)
      Fail(line.number, fmt::format("a field at column {}; the fields of {} are at column {}",
                                    line.indent + 1, name, field_indent + 1));
    std::string field;
    std::string_view rest;
    if (!SplitKey(line.content, &field, &rest))
      Fail(line.number,
           fmt::format("'{}' in {}: 'rows: N', 'cols: N', 'dt: d' or 'data: [...]' expected",
                       Excerpt(line.content), name));
    const bool seen = (field == "rows" && rows) || (field == "cols" && cols) ||
                      (field == "dt" && depth) || (field == "data" && data);
    if (seen) Fail(line.number, fmt::format("'{}' appears twice in {}", field, name));
    if (IsEmptyOrComment(rest))
      Fail(line.number, fmt::format("'{}:' in {} has no value", field, name));
    if (field == "rows" || field == "cols") {
      const YamlScalar size = ParseScalarCounted(&rest, line.number, ScalarContext::kBlock);
      ExpectLineEnd(rest, line.number, "'" + field + "'");
      if (size.kind != YamlScalar::Kind::kInteger || size.integer < 0 ||
          size.integer > kMaxYamlMatrixValues)
        Fail(line.number, fmt::format("'{}: {}' in {}: an integer in [0, {}] expected", field,
                                      Excerpt(size.text), name, kMaxYamlMatrixValues));
      (field == "rows" ? rows : cols) = size.integer;
    } else if (field == "dt") {
      const YamlScalar dt = ParseScalarCounted(&rest, line.number, ScalarContext::kBlock);
      ExpectLineEnd(rest, line.number, "'dt'");
      depth = ParseMatrixDepth(dt, name, source_);
    } else if (field == "data") {
      if (rest[0] != '[')
        Fail(line.number, fmt::format("'data' of {}: a list '[ ... ]' of numbers expected", name));
      data_line = line.number;
      int end_line = line.number;
      data = ParseFlowList(&end_line, &rest, kMaxYamlMatrixValues, "'data' of " + name);
      ExpectLineEnd(rest, end_line, "the data of " + name);
    } else {
      Fail(line.number,
           fmt::format("unknown field '{}' in {}: rows, cols, dt and data expected", field, name));
    }
  }
  for (const auto& [present, field] : {std::pair{rows.has_value(), "rows"},
                                       {cols.has_value(), "cols"},
                                       {depth.has_value(), "dt"},
                                       {data.has_value(), "data"}})
    if (!present)
      Fail(key_line.number,
           fmt::format("{} lacks '{}' (rows, cols, dt and data expected)", matrix, field));

  const int64_t count = *rows * *cols;
  if (count > kMaxYamlMatrixValues)
    Fail(key_line.number, fmt::format("{} is {} x {} = {} values, more than the {} vbc reads",
                                      matrix, *rows, *cols, count, kMaxYamlMatrixValues));
  if (count != static_cast<int64_t>(data->size()))
    Fail(data_line,
         fmt::format("{} is {} x {} but its data holds {} values: rows x cols = {} expected", name,
                     *rows, *cols, data->size(), count));
  YamlValue value;
  value.kind = YamlValue::Kind::kMatrix;
  value.matrix.rows = static_cast<int>(*rows);
  value.matrix.cols = static_cast<int>(*cols);
  value.matrix.depth = *depth;
  value.matrix.data = MatrixEntries(*data, *depth, name, source_);
  return value;
}

}  // namespace

const YamlValue* YamlDocument::Find(std::string_view key) const {
  const auto it = values.find(key);
  return it == values.end() ? nullptr : &it->second;
}

YamlDocument ParseOpenCvYaml(std::string_view text, const std::string& source) {
  return Parser(text, source).Parse();
}

YamlDocument ReadOpenCvYaml(const std::filesystem::path& path) {
  return ParseOpenCvYaml(ReadFileToString(path, kMaxYamlFileBytes), path.string());
}

}  // namespace vbc
