#include "vbc/motion/bvh_validate.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <set>

#include "vbc/util/exception.h"
#include "vbc/util/limits.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

// The number forms Assimp's BVH loader reads (its fast_atoreal_move): [+-] digits [. digits] or
// [+-] . digits, then [eE [+-] digits]. strtod reads more ("0.", "0x1p3", "inf"), which Assimp then
// refuses halfway through its import (leaking what it had built, as fuzzing showed).
bool IsBvhNumber(std::string_view t) {
  size_t i = 0;
  const auto digits = [&] {
    const size_t start = i;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
    return i > start;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  const bool whole = digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    if (!digits()) return false;
  } else if (!whole) {
    return false;
  }
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == t.size();
}

struct Token {
  std::string text;
  int line;
};

// Splits one line into whitespace-separated tokens.
void Tokenize(std::string_view line, int line_no, std::vector<Token>* tokens) {
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t b = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > b) tokens->push_back({std::string(line.substr(b, i - b)), line_no});
  }
}

class HeaderParser {
 public:
  HeaderParser(std::vector<Token> tokens, std::string source)
      : tokens_(std::move(tokens)), source_(std::move(source)) {}

  // Parses HIERARCHY ... up to (not including) MOTION; returns the index of the MOTION token.
  size_t Parse(BvhHeader* header) {
    header_ = header;
    Expect("HIERARCHY");
    if (Peek() != "ROOT") Fail(Line(), fmt::format("expected 'ROOT', found '{}'", Peek()));
    ++pos_;
    ParseJoint(-1, 1);
    if (Peek() == "}") Fail(Line(), "unbalanced braces: '}' has no matching '{'");
    if (Peek() == "ROOT") Fail(Line(), "a second ROOT is not supported");
    if (Peek() != "MOTION") {
      Fail(Line(), fmt::format("expected 'MOTION' after the hierarchy, found '{}'", Peek()));
    }
    return pos_;
  }

 private:
  static constexpr const char* kEof = "<end of file>";

  std::string Peek() const { return pos_ < tokens_.size() ? tokens_[pos_].text : kEof; }
  int Line() const {
    if (pos_ < tokens_.size()) return tokens_[pos_].line;
    return tokens_.empty() ? 1 : tokens_.back().line;
  }
  [[noreturn]] void Fail(int line, const std::string& problem) const {
    throw InputError(source_, fmt::format("line {}", line), problem);
  }
  void Expect(const std::string& word) {
    if (Peek() != word) Fail(Line(), fmt::format("expected '{}', found '{}'", word, Peek()));
    ++pos_;
  }
  double Number(const std::string& what) {
    const std::string t = Peek();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t == kEof || end == t.c_str() || *end != '\0') {
      Fail(Line(), fmt::format("expected a number for {}, found '{}'", what, t));
    }
    if (!std::isfinite(v)) Fail(Line(), fmt::format("{} is not finite ('{}')", what, t));
    if (!IsBvhNumber(t)) Fail(Line(), fmt::format("expected a number for {} written as digits, found '{}'", what, t));
    ++pos_;
    return v;
  }
  Vec3d Offset() {
    Expect("OFFSET");
    Vec3d o;
    for (int k = 0; k < 3; ++k) {
      const int line = Line();
      o[k] = Number("OFFSET");
      if (std::abs(o[k]) > kMaxMotionCoordinate) {
        Fail(line, fmt::format("OFFSET {:g} is outside the allowed [-{:g}, {:g}] file units", o[k],
                               kMaxMotionCoordinate, kMaxMotionCoordinate));
      }
    }
    return o;
  }
  // The joint name: the one token after ROOT/JOINT on its line (Assimp's loader reads one word
  // and then expects '{').
  std::string Name(int line) {
    std::string name;
    int words = 0;
    while (pos_ < tokens_.size() && tokens_[pos_].line == line) {
      name += (name.empty() ? "" : " ") + tokens_[pos_++].text;
      ++words;
    }
    if (name.empty()) Fail(line, "joint without a name");
    if (words > 1) Fail(line, fmt::format("joint name '{}' has a space: a BVH joint name is one word", name));
    if (name.find_first_of("{}") != std::string::npos)  // Assimp reads a brace as a token of its own
      Fail(line, fmt::format("joint name '{}' holds a brace", name));
    return name;
  }

  // Parses the joint whose ROOT/JOINT token was just consumed, `depth` levels deep (ROOT is 1).
  // The depth and joint count are bounded, so a malicious chain cannot overflow the stack.
  void ParseJoint(int parent, int depth) {
    const int line = tokens_[pos_ - 1].line;
    BvhJointHeader joint;
    joint.name = Name(line);
    if (depth > kMaxBvhDepth) {
      Fail(line, fmt::format("joint '{}' is nested {} levels deep, more than the allowed {}", joint.name, depth,
                             kMaxBvhDepth));
    }
    if (header_->joints.size() >= static_cast<size_t>(kMaxBvhJoints)) {
      Fail(line, fmt::format("joint '{}' is joint number {}, more than the allowed {} joints", joint.name,
                             header_->joints.size() + 1, kMaxBvhJoints));
    }
    joint.parent = parent;
    joint.line = line;
    if (Peek() != "{") Fail(Line(), fmt::format("expected '{{' after joint '{}', found '{}'", joint.name, Peek()));
    const int open_line = Line();
    ++pos_;
    joint.offset = Offset();
    const int index = static_cast<int>(header_->joints.size());
    header_->joints.push_back(joint);
    if (Peek() == "CHANNELS") ParseChannels(index);
    while (true) {
      const std::string t = Peek();
      if (t == "}") {
        ++pos_;
        return;
      }
      if (t == "JOINT") {
        ++pos_;
        ParseJoint(index, depth + 1);
      } else if (t == "End") {
        const int end_line = Line();
        ++pos_;
        if (Peek() != "Site") Fail(end_line, fmt::format("expected 'End Site' (as Assimp reads it), found 'End {}'", Peek()));
        ++pos_;
        Expect("{");
        const Vec3d tail = Offset();
        if (Peek() != "}") {
          Fail(Line(), fmt::format("unbalanced braces: End Site of '{}' (line {}) is not closed, "
                                   "found '{}'", header_->joints[index].name, end_line, Peek()));
        }
        ++pos_;
        header_->joints[index].has_end_site = true;
        header_->joints[index].end_site = tail;
      } else if (t == kEof || t == "MOTION") {
        Fail(Line(), fmt::format("unbalanced braces: joint '{}' (line {}) opened at line {} is "
                                 "never closed before {}", header_->joints[index].name, line,
                                 open_line, t == kEof ? "the end of the file" : "MOTION"));
      } else if (t == "CHANNELS") {
        Fail(Line(), fmt::format("CHANNELS of joint '{}' must follow its OFFSET",
                                 header_->joints[index].name));
      } else {
        Fail(Line(), fmt::format("unexpected '{}' in joint '{}' (expected JOINT, End Site or '}}')",
                                 t, header_->joints[index].name));
      }
    }
  }

  void ParseChannels(int index) {
    static const std::set<std::string> kNames = {"Xposition", "Yposition", "Zposition",
                                                 "Xrotation", "Yrotation", "Zrotation"};
    const int line = Line();
    ++pos_;
    const double count = Number("the CHANNELS count");
    if (count < 0 || count != std::floor(count)) {
      Fail(line, fmt::format("bad CHANNELS count {}", count));
    }
    std::vector<std::string> names;
    while (pos_ < tokens_.size() && tokens_[pos_].line == line) names.push_back(tokens_[pos_++].text);
    BvhJointHeader& joint = header_->joints[index];
    if (static_cast<double>(names.size()) != count) {
      Fail(line, fmt::format("wrong channel count: joint '{}' says CHANNELS {} but lists {} "
                             "channel name(s) ({})",
                             joint.name, count, names.size(), JoinNames(names, " ")));
    }
    std::set<std::string> seen;
    for (const std::string& n : names) {
      if (!kNames.count(n)) {
        Fail(line, fmt::format("unsupported channel '{}' in joint '{}' (supported: Xposition "
                               "Yposition Zposition Xrotation Yrotation Zrotation)", n, joint.name));
      }
      if (!seen.insert(n).second) {
        Fail(line, fmt::format("channel '{}' repeated in joint '{}'", n, joint.name));
      }
    }
    joint.channels = names;
    header_->num_channels += static_cast<int>(names.size());
  }

  std::vector<Token> tokens_;
  std::string source_;
  BvhHeader* header_ = nullptr;
  size_t pos_ = 0;
};

}  // namespace

BvhHeader ValidateBvh(const std::string& text, const std::string& source) {
  // Split into lines; the hierarchy and the MOTION block head are tokenized, frame lines are
  // checked one by one.
  std::vector<std::string_view> lines;
  {
    size_t b = 0;
    while (b <= text.size()) {
      size_t e = text.find('\n', b);
      if (e == std::string::npos) e = text.size();
      std::string_view l(text.data() + b, e - b);
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      lines.push_back(l);
      b = e + 1;
    }
  }
  auto fail = [&](int line, const std::string& problem) -> void {
    throw InputError(source, fmt::format("line {}", line), problem);
  };

  // The hierarchy: every line up to and including the one starting with MOTION.
  int motion_line = -1;
  std::vector<Token> tokens;
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string trimmed = Trim(lines[i]);
    Tokenize(lines[i], static_cast<int>(i) + 1, &tokens);
    if (trimmed.rfind("MOTION", 0) == 0) {
      motion_line = static_cast<int>(i) + 1;
      break;
    }
  }
  if (tokens.empty()) throw InputError(source, "", "empty BVH file");
  BvhHeader header;
  HeaderParser(tokens, source).Parse(&header);

  // "Frames: N" and "Frame Time: dt" on the next non-empty lines.
  size_t li = static_cast<size_t>(motion_line);  // index of the line after MOTION
  auto next_nonempty = [&]() {
    while (li < lines.size() && Trim(lines[li]).empty()) ++li;
    return li < lines.size();
  };
  if (!next_nonempty()) fail(motion_line, "truncated: no 'Frames:' line after MOTION");
  {
    std::vector<Token> t;
    Tokenize(lines[li], static_cast<int>(li) + 1, &t);
    if (t.empty() || t[0].text.rfind("Frames:", 0) != 0) {
      fail(static_cast<int>(li) + 1, fmt::format("expected 'Frames: <count>', found '{}'", Trim(lines[li])));
    }
    std::string value = t[0].text.size() > 7 ? t[0].text.substr(7) : (t.size() > 1 ? t[1].text : "");
    char* end = nullptr;
    const long n = std::strtol(value.c_str(), &end, 10);
    if (value.empty() || *end != '\0' || n < 0) {
      fail(static_cast<int>(li) + 1, fmt::format("bad frame count '{}' (expected an integer >= 1)", value));
    }
    if (n == 0) fail(static_cast<int>(li) + 1, "zero frames ('Frames: 0'): the motion is empty");
    if (n > kMaxMotionFrames) {
      fail(static_cast<int>(li) + 1, fmt::format("'Frames: {}' is outside the allowed [1, {}]", value,
                                                 kMaxMotionFrames));
    }
    header.num_frames = static_cast<int>(n);
  }
  const int frames_line = static_cast<int>(li) + 1;
  ++li;
  if (!next_nonempty()) fail(frames_line, "missing 'Frame Time:' line after 'Frames:'");
  {
    const std::string l = Trim(lines[li]);
    if (l.rfind("Frame Time:", 0) != 0) {
      fail(static_cast<int>(li) + 1,
           fmt::format("missing 'Frame Time: <seconds>' after 'Frames:' (found '{}')", l.substr(0, 40)));
    }
    const std::string value = Trim(l.substr(11));
    char* end = nullptr;
    const double dt = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !IsBvhNumber(value) || !std::isfinite(dt) || dt <= 0) {
      fail(static_cast<int>(li) + 1, fmt::format("bad frame time '{}' (expected seconds > 0)", value));
    }
    if (!(1 / dt >= kMinFrameRate && 1 / dt <= kMaxFrameRate)) {
      fail(static_cast<int>(li) + 1,
           fmt::format("'Frame Time: {}' is outside the allowed [{:g}, {:g}] seconds ({:g} to {:g} fps)", value,
                       1 / kMaxFrameRate, 1 / kMinFrameRate, kMinFrameRate, kMaxFrameRate));
    }
    header.frame_time_s = dt;
  }
  const int frame_time_line = static_cast<int>(li) + 1;
  ++li;

  // Frame lines: exactly num_channels finite numbers each.
  int frame = 0;
  int extra_lines = 0;
  int last_line = frame_time_line;
  for (; li < lines.size(); ++li) {
    const std::string_view l = lines[li];
    const int line_no = static_cast<int>(li) + 1;
    size_t count = 0;
    size_t i = 0;
    bool any = false;
    while (i < l.size()) {
      while (i < l.size() && std::isspace(static_cast<unsigned char>(l[i]))) ++i;
      if (i >= l.size()) break;
      size_t b = i;
      while (i < l.size() && !std::isspace(static_cast<unsigned char>(l[i]))) ++i;
      any = true;
      const std::string tok(l.substr(b, i - b));
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0') {
        fail(line_no, fmt::format("frame {}: value {} is not a number ('{}')", frame, count + 1, tok));
      }
      if (!std::isfinite(v)) {
        fail(line_no, fmt::format("frame {}: value {} is not finite ('{}')", frame, count + 1, tok));
      }
      if (!IsBvhNumber(tok)) {
        fail(line_no, fmt::format("frame {}: value {} is not a number written as digits ('{}')", frame, count + 1, tok));
      }
      ++count;
    }
    if (!any) continue;
    if (frame >= header.num_frames) {
      ++extra_lines;
      continue;
    }
    if (static_cast<int>(count) != header.num_channels) {
      bool last = true;
      for (size_t k = li + 1; k < lines.size(); ++k) {
        if (!Trim(lines[k]).empty()) {
          last = false;
          break;
        }
      }
      if (last && static_cast<int>(count) < header.num_channels) {
        fail(line_no, fmt::format("truncated: frame {} has {} of {} values (the file ends mid-frame)",
                                  frame, count, header.num_channels));
      }
      fail(line_no, fmt::format("wrong channel count: frame {} has {} values, the hierarchy's "
                                "CHANNELS sum to {}", frame, count, header.num_channels));
    }
    last_line = line_no;
    ++frame;
  }
  if (frame < header.num_frames) {
    fail(last_line, fmt::format("truncated: 'Frames: {}' (line {}) but only {} frame line(s) follow",
                                header.num_frames, frames_line, frame));
  }
  // One frame line more than declared is a common exporter slip (Debian's Boxing_Toes.bvh has
  // it): read the declared frames and say so. More is a file that says one thing and holds
  // another.
  if (extra_lines > kMaxExtraBvhFrameLines) {
    fail(frames_line, fmt::format("'Frames: {}' but {} frame lines follow (the counts must agree)",
                                  header.num_frames, header.num_frames + extra_lines));
  }
  header.extra_frame_lines = extra_lines;
  return header;
}

}  // namespace vbc
