#include "vbc/camera/yaml_scalar.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "vbc/util/exception.h"

namespace vbc {

namespace {

constexpr char kSubset[] =
    "is not part of the YAML vbc reads (OpenCV's: key: value, [lists], '- item' lists, "
    "!!opencv-matrix)";

[[noreturn]] void Fail(const std::string& source, int line, const std::string& problem) {
  throw InputError(source, fmt::format("line {}", line), problem);
}

// The body of "...": escapes resolved; *rest is left after the closing quote.
std::string ReadDoubleQuoted(std::string_view* rest, const std::string& source, int line) {
  const std::string_view s = *rest;
  std::string text;
  for (size_t i = 1; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '"') {
      rest->remove_prefix(i + 1);
      return text;
    }
    if (c != '\\') {
      text += c;
      continue;
    }
    if (++i == s.size()) break;
    switch (s[i]) {
      case '"':
        text += '"';
        break;
      case '\\':
        text += '\\';
        break;
      case '/':
        text += '/';
        break;
      case '\'':
        text += '\'';
        break;  // OpenCV writes a' as "a\'"
      case 'n':
        text += '\n';
        break;
      case 't':
        text += '\t';
        break;
      case 'r':
        text += '\r';
        break;
      default:
        Fail(source, line,
             fmt::format(
                 "unknown escape '\\{}' in a quoted string: \\\", \\', \\\\, \\/, \\n, \\t or "
                 "\\r expected",
                 s[i]));
    }
  }
  Fail(source, line, "a string opened with '\"' is not closed on its line");
}

// The body of '...' ('' is a quote); *rest is left after the closing quote.
std::string ReadSingleQuoted(std::string_view* rest, const std::string& source, int line) {
  const std::string_view s = *rest;
  std::string text;
  for (size_t i = 1; i < s.size(); ++i) {
    if (s[i] != '\'') {
      text += s[i];
    } else if (i + 1 < s.size() && s[i + 1] == '\'') {
      text += '\'';
      ++i;
    } else {
      rest->remove_prefix(i + 1);
      return text;
    }
  }
  Fail(source, line, "a string opened with \"'\" is not closed on its line");
}

// Refuses a plain scalar that starts with one of YAML's indicators outside the subset.
void CheckPlainStart(std::string_view s, ScalarContext context, const std::string& source,
                     int line) {
  const char c = s[0];
  const bool before_blank = s.size() == 1 || IsBlank(s[1]);
  std::string what;
  if (c == '[') {
    what = context == ScalarContext::kFlow ? "a list inside a list" : "a list as a list item";
  } else if (c == '{' || c == '}') {
    what = "a flow mapping ('{...}')";
  } else if (c == ']' || c == ',') {
    what = fmt::format("a value starting with '{}'", c);
  } else if (c == '!') {
    what = "a tag here (only a top-level key's value may be '!!opencv-matrix')";
  } else if (c == '&' || c == '*') {
    what = "an anchor or alias ('&', '*')";
  } else if (c == '|' || c == '>') {
    what = "a block scalar ('|', '>')";
  } else if (c == '%' || c == '@' || c == '`') {
    what = fmt::format("a value starting with the reserved '{}'", c);
  } else if (c == '-' && before_blank) {
    what = "a '- ' list item here (items go on lines of their own, below 'key:')";
  } else if ((c == '?' || c == ':') && before_blank) {
    what = fmt::format("a mapping ('{} ')", c);
  } else {
    return;
  }
  Fail(source, line, fmt::format("'{}': {} {}", Excerpt(s), what, kSubset));
}

// Where a plain scalar ends: at " #", at the line's end, and in a list at ',' or ']'.
size_t PlainEnd(std::string_view s, ScalarContext context, const std::string& source, int line) {
  const bool flow = context == ScalarContext::kFlow;
  for (size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '#' && i > 0 && IsBlank(s[i - 1])) return i;
    if (flow && (c == ',' || c == ']')) return i;
    const bool at_end =
        i + 1 == s.size() || IsBlank(s[i + 1]) || (flow && (s[i + 1] == ',' || s[i + 1] == ']'));
    if (c == ':' && at_end)
      Fail(source, line,
           fmt::format("'{}': a ': ' inside a value (a mapping) {}; quote the string", Excerpt(s),
                       kSubset));
    if (flow && (c == '[' || c == '{' || c == '}'))
      Fail(source, line,
           fmt::format("'{}': a '{}' inside a list item (a nested collection) {}", Excerpt(s), c,
                       kSubset));
  }
  return s.size();
}

size_t SkipDigits(std::string_view s, size_t i) {
  while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
  return i;
}

// Sets *scalar's kind and value when its text has one of OpenCV's number forms.
void ClassifyNumber(YamlScalar* scalar, const std::string& source) {
  const std::string_view s = scalar->text;
  const bool sign = !s.empty() && (s[0] == '+' || s[0] == '-');
  const std::string_view body = s.substr(sign ? 1 : 0);
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    scalar->kind = YamlScalar::Kind::kReal;
    scalar->number = (s[0] == '-' ? -1 : 1) * std::numeric_limits<double>::infinity();
    return;
  }
  if (!sign && (body == ".nan" || body == ".Nan" || body == ".NaN" || body == ".NAN")) {
    scalar->kind = YamlScalar::Kind::kReal;
    scalar->number = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  // [digits][.digits][e[+-]digits], with a digit in the mantissa.
  size_t i = SkipDigits(body, 0);
  size_t mantissa_digits = i;
  bool real = false, negative_exponent = false;
  if (i < body.size() && body[i] == '.') {
    real = true;
    const size_t fraction = SkipDigits(body, i + 1);
    mantissa_digits += fraction - i - 1;
    i = fraction;
  }
  if (mantissa_digits == 0) return;
  if (i < body.size() && (body[i] == 'e' || body[i] == 'E')) {
    real = true;
    ++i;
    if (i < body.size() && (body[i] == '+' || body[i] == '-')) negative_exponent = body[i++] == '-';
    const size_t exponent = SkipDigits(body, i);
    if (exponent == i) return;
    i = exponent;
  }
  if (i != body.size()) return;

  // from_chars takes a '-' but no '+'.
  const std::string_view digits = s[0] == '+' ? body : s;
  if (!real) {
    int64_t integer = 0;
    const auto [end, error] =
        std::from_chars(digits.data(), digits.data() + digits.size(), integer);
    if (error == std::errc() && end == digits.data() + digits.size()) {
      scalar->kind = YamlScalar::Kind::kInteger;
      scalar->integer = integer;
      scalar->number = static_cast<double>(integer);
      return;
    }
  }
  double number = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), number);
  if (error == std::errc::result_out_of_range) {
    if (!negative_exponent)
      Fail(source, scalar->line, fmt::format("'{}' is beyond a double's range", Excerpt(s)));
    number = s[0] == '-' ? -0.0 : 0.0;  // below it: zero, as strtod gives
  } else if (error != std::errc() || end != digits.data() + digits.size()) {
    Fail(source, scalar->line, fmt::format("'{}' cannot be read as a number", Excerpt(s)));
  }
  scalar->kind = YamlScalar::Kind::kReal;
  scalar->number = number;
}

}  // namespace

std::string_view TrimBlanks(std::string_view s) {
  while (!s.empty() && IsBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsBlank(s.back())) s.remove_suffix(1);
  return s;
}

bool IsEmptyOrComment(std::string_view s) {
  s = TrimBlanks(s);
  return s.empty() || s[0] == '#';
}

std::string Excerpt(std::string_view s) {
  constexpr size_t kMax = 40;
  return s.size() <= kMax ? std::string(s) : std::string(s.substr(0, kMax)) + "...";
}

YamlScalar ParseYamlScalar(std::string_view* rest, ScalarContext context, const std::string& source,
                           int line) {
  YamlScalar scalar;
  scalar.line = line;
  const char first = (*rest)[0];
  if (first == '"') {
    scalar.text = ReadDoubleQuoted(rest, source, line);
    return scalar;
  }
  if (first == '\'') {
    scalar.text = ReadSingleQuoted(rest, source, line);
    return scalar;
  }
  CheckPlainStart(*rest, context, source, line);
  const size_t end = PlainEnd(*rest, context, source, line);
  scalar.text = std::string(TrimBlanks(rest->substr(0, end)));
  rest->remove_prefix(end);
  ClassifyNumber(&scalar, source);
  return scalar;
}

}  // namespace vbc
