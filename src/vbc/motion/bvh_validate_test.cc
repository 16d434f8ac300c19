// Bad BVH input: each malformed file gives an InputError naming the file, the line and the problem.
#include "vbc/motion/bvh_validate.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "vbc/motion/motion_import.h"
#include "vbc/motion/motion_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace {

// 9 channels per frame; lines: 12 MOTION, 13 Frames, 14 Frame Time, 15-17 frames.
constexpr const char* kHeader = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 2 0
    CHANNELS 3 Zrotation Xrotation Yrotation
  }
}
)";
constexpr const char* kMotion = R"(MOTION
Frames: 3
Frame Time: 0.0333333
0 0 0 0 0 0 0 0 0
1 0 0 0 0 0 0 10 0
2 0 0 0 0 0 0 20 0
)";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return s.replace(at, from.size(), to);
}

// Imports `text` as a file and returns the InputError message ("" if none was thrown).
std::string ImportError(const std::string& name, const std::string& text) {
  const auto path = testing::WriteTempFile("bvh_validate", name, text);
  try {
    ImportMotion({}, path);
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(name), std::string::npos) << "message does not name the file: " << message;
    return message;
  }
  return "";
}

TEST(BvhValidate, GoodFileParses) {
  const BvhHeader h = ValidateBvh(std::string(kHeader) + kMotion, "good.bvh");
  ASSERT_EQ(h.joints.size(), 2u);
  EXPECT_EQ(h.num_channels, 9);
  EXPECT_EQ(h.num_frames, 3);
  EXPECT_NEAR(h.frame_time_s, 1.0 / 30, 1e-6);
  EXPECT_EQ(h.joints[1].parent, 0);
  EXPECT_EQ(ImportError("good.bvh", std::string(kHeader) + kMotion), "");
}

// Numbers in the forms Assimp's BVH loader reads pass; what only strtod reads ("2.", hex, "inf")
// is refused by line before Assimp sees it (it used to fail halfway through its import, leaking).
TEST(BvhValidate, NumbersAssimpCannotReadAreRefusedByLine) {
  const std::string good = std::string(Replace(kHeader, "OFFSET 0 2 0", "OFFSET +.5 2.0e0 -0.000000")) +
                           Replace(kMotion, "1 0 0 0 0 0 0 10 0", "1 0 0 0 0 0 0 1E1 0");
  EXPECT_EQ(ImportError("numbers_good.bvh", good), "");
  for (const char* bad : {"2.", "0x2", "inf", "2e", "."}) {
    SCOPED_TRACE(bad);
    const std::string in_offset = Replace(kHeader, "OFFSET 0 2 0", std::string("OFFSET 0 ") + bad + " 0") + kMotion;
    const std::string e = ImportError("number_offset.bvh", in_offset);
    EXPECT_NE(e.find("line 8"), std::string::npos) << e;
    const std::string in_frame = std::string(kHeader) + Replace(kMotion, "1 0 0 0 0 0 0 10 0", std::string("1 0 0 0 0 0 0 ") + bad + " 0");
    const std::string f = ImportError("number_frame.bvh", in_frame);
    EXPECT_NE(f.find("line 16"), std::string::npos) << f;
    EXPECT_NE(f.find("frame 1: value 8"), std::string::npos) << f;
  }
}

// A joint name of two words, or with a brace (Assimp reads one word, a brace as a token of its own,
// and stopped there), is refused by line and name (fuzz findings: Assimp leaked what it had built).
TEST(BvhValidate, JointNameWithASpaceIsRefused) {
  const std::string text = Replace(kHeader, "JOINT Chest", "JOINT Upper Chest") + kMotion;
  const std::string e = ImportError("name_space.bvh", text);
  EXPECT_NE(e.find("line 6"), std::string::npos) << e;
  EXPECT_NE(e.find("'Upper Chest' has a space"), std::string::npos) << e;
  const std::string brace = ImportError("name_brace.bvh", Replace(kHeader, "JOINT Chest", "JOINT {Chest") + kMotion);
  EXPECT_NE(brace.find("'{Chest' holds a brace"), std::string::npos) << brace;
  // Likewise "End site": Assimp reads only "End Site".
  const std::string end_site = std::string(kHeader).insert(std::string(kHeader).find("  }\n}"),
                                                           "    End site\n    {\n      OFFSET 0 1 0\n    }\n");
  const std::string site = ImportError("end_site.bvh", end_site + kMotion);
  EXPECT_NE(site.find("expected 'End Site'"), std::string::npos) << site;
}

TEST(BvhValidate, TruncatedFileHasFewerFrameLines) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "2 0 0 0 0 0 0 20 0\n", "");
  const std::string e = ImportError("truncated_lines.bvh", text);
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  EXPECT_NE(e.find("Frames: 3"), std::string::npos) << e;
  EXPECT_NE(e.find("only 2 frame line"), std::string::npos) << e;
}

TEST(BvhValidate, TruncatedFileEndsMidFrame) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "2 0 0 0 0 0 0 20 0\n", "2 0 0 0");
  const std::string e = ImportError("truncated_mid.bvh", text);
  EXPECT_NE(e.find("line 17"), std::string::npos) << e;
  EXPECT_NE(e.find("truncated: frame 2 has 4 of 9 values"), std::string::npos) << e;
}

TEST(BvhValidate, WrongChannelCountInAFrame) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "1 0 0 0 0 0 0 10 0", "1 0 0 0 0 0 0 10");
  const std::string e = ImportError("wrong_count.bvh", text);
  EXPECT_NE(e.find("line 16"), std::string::npos) << e;
  EXPECT_NE(e.find("wrong channel count: frame 1 has 8 values"), std::string::npos) << e;
  EXPECT_NE(e.find("sum to 9"), std::string::npos) << e;
}

TEST(BvhValidate, ChannelsCountDisagreesWithNames) {
  const std::string text =
      Replace(kHeader, "CHANNELS 3 Zrotation Xrotation Yrotation", "CHANNELS 3 Zrotation Xrotation") + kMotion;
  const std::string e = ImportError("channels_names.bvh", text);
  EXPECT_NE(e.find("line 9"), std::string::npos) << e;
  EXPECT_NE(e.find("CHANNELS 3 but lists 2"), std::string::npos) << e;
}

TEST(BvhValidate, UnsupportedChannelName) {
  const std::string text = Replace(kHeader, "Zrotation Xrotation Yrotation\n  }", "Zrotation Xrotation Wrotation\n  }") + kMotion;
  const std::string e = ImportError("channel_name.bvh", text);
  EXPECT_NE(e.find("unsupported channel 'Wrotation'"), std::string::npos) << e;
}

TEST(BvhValidate, NanInAFrame) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "1 0 0 0 0 0 0 10 0", "1 0 0 nan 0 0 0 10 0");
  const std::string e = ImportError("nan.bvh", text);
  EXPECT_NE(e.find("line 16"), std::string::npos) << e;
  EXPECT_NE(e.find("frame 1: value 4 is not finite ('nan')"), std::string::npos) << e;
  const std::string inf = std::string(kHeader) + Replace(kMotion, "2 0 0 0", "2 0 0 -inf");
  EXPECT_NE(ImportError("inf.bvh", inf).find("not finite"), std::string::npos);
}

TEST(BvhValidate, MissingFrameTime) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "Frame Time: 0.0333333\n", "");
  const std::string e = ImportError("no_frame_time.bvh", text);
  EXPECT_NE(e.find("line 14"), std::string::npos) << e;
  EXPECT_NE(e.find("missing 'Frame Time"), std::string::npos) << e;
}

TEST(BvhValidate, ZeroFrames) {
  const std::string text = std::string(kHeader) + "MOTION\nFrames: 0\nFrame Time: 0.01\n";
  const std::string e = ImportError("zero_frames.bvh", text);
  EXPECT_NE(e.find("line 13"), std::string::npos) << e;
  EXPECT_NE(e.find("zero frames"), std::string::npos) << e;
}

TEST(BvhValidate, UnbalancedBraces) {
  // The chest's closing brace is missing.
  const std::string open = Replace(kHeader, "    CHANNELS 3 Zrotation Xrotation Yrotation\n  }\n",
                                   "    CHANNELS 3 Zrotation Xrotation Yrotation\n") + kMotion;
  std::string e = ImportError("open_brace.bvh", open);
  EXPECT_NE(e.find("unbalanced braces"), std::string::npos) << e;
  EXPECT_NE(e.find("joint 'Hips' (line 2)"), std::string::npos) << e;
  // One closing brace too many.
  const std::string extra = std::string(kHeader) + "}\n" + kMotion;
  e = ImportError("extra_brace.bvh", extra);
  EXPECT_NE(e.find("line 12"), std::string::npos) << e;
  EXPECT_NE(e.find("no matching '{'"), std::string::npos) << e;
}

// A chain of `depth` joints, each one level below the previous, with 3 rotation channels each.
std::string DeepChain(int depth) {
  std::string text = "HIERARCHY\nROOT j0\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int j = 1; j < depth; ++j) {
    text += fmt::format("JOINT j{}\n{{\n OFFSET 0 1 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n", j);
  }
  for (int j = 0; j < depth; ++j) text += "}\n";
  text += "MOTION\nFrames: 1\nFrame Time: 0.0333333\n";
  for (int j = 0; j < depth; ++j) text += "0 0 0 ";
  return text + "\n";
}

// An 11,000-deep chain overflowed the stack of the recursive parser (issue 26).
TEST(BvhValidate, JointChainDeeperThanTheLimit) {
  EXPECT_EQ(ValidateBvh(DeepChain(kMaxBvhDepth), "deep.bvh").joints.size(), static_cast<size_t>(kMaxBvhDepth));
  const std::string e = ImportError("too_deep.bvh", DeepChain(11000));
  EXPECT_NE(e.find(fmt::format("joint 'j{}' is nested {} levels deep, more than the allowed {}", kMaxBvhDepth,
                               kMaxBvhDepth + 1, kMaxBvhDepth)),
            std::string::npos)
      << e;
}

TEST(BvhValidate, MoreJointsThanTheLimit) {
  std::string text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int j = 1; j <= kMaxBvhJoints; ++j) text += fmt::format("JOINT j{}\n{{\n OFFSET 0 1 0\n}}\n", j);
  text += "}\nMOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0\n";
  const std::string e = ImportError("many_joints.bvh", text);
  EXPECT_NE(e.find(fmt::format("more than the allowed {} joints", kMaxBvhJoints)), std::string::npos) << e;
}

// Frame Time 1e300 ended in "internal error: vector::_M_default_append" when resampled (issue 26).
TEST(BvhValidate, FrameTimeOutsideTheLimits) {
  for (const char* dt : {"1e300", "1e-9"}) {
    const std::string text = std::string(kHeader) + Replace(kMotion, "Frame Time: 0.0333333", std::string("Frame Time: ") + dt);
    const std::string e = ImportError("frame_time.bvh", text);
    EXPECT_NE(e.find("line 14"), std::string::npos) << e;
    EXPECT_NE(e.find(std::string("'Frame Time: ") + dt + "' is outside the allowed [0.001, 100] seconds"),
              std::string::npos)
        << e;
  }
}

TEST(BvhValidate, FrameCountOutsideTheLimit) {
  const std::string text = std::string(kHeader) + Replace(kMotion, "Frames: 3", "Frames: 99999999999999999999");
  const std::string e = ImportError("many_frames.bvh", text);
  EXPECT_NE(e.find(fmt::format("'Frames: 99999999999999999999' is outside the allowed [1, {}]", kMaxMotionFrames)),
            std::string::npos)
      << e;
}

// Frames: 100 with 200 data rows silently used 100 (issue 26). One extra line (Debian's
// Boxing_Toes.bvh has one) is read as the declared count and noted.
TEST(BvhValidate, MoreFrameLinesThanFrames) {
  const std::string one_more = std::string(kHeader) + Replace(kMotion, "Frames: 3", "Frames: 2");
  EXPECT_EQ(ValidateBvh(one_more, "one_more.bvh").extra_frame_lines, 1);
  const auto path = testing::WriteTempFile("bvh_validate", "one_more.bvh", one_more);
  const Motion motion = ImportMotion({}, path);
  EXPECT_EQ(motion.num_frames(), 2);
  EXPECT_NE(JoinNames(motion.notes).find("1 frame line after the declared 'Frames: 2' ignored"), std::string::npos)
      << JoinNames(motion.notes);
  const std::string two_more = std::string(kHeader) + Replace(kMotion, "Frames: 3", "Frames: 1");
  const std::string e = ImportError("two_more.bvh", two_more);
  EXPECT_NE(e.find("line 13"), std::string::npos) << e;
  EXPECT_NE(e.find("'Frames: 1' but 3 frame lines follow"), std::string::npos) << e;
}

// A root OFFSET of 1e300 surfaced as an OrbitPathOptions error in `query create` (issue 26).
TEST(BvhValidate, OffsetOutsideTheLimit) {
  const std::string text = Replace(kHeader, "OFFSET 0 0 0", "OFFSET 1e300 0 0") + kMotion;
  const std::string e = ImportError("huge_offset.bvh", text);
  EXPECT_NE(e.find("line 4: OFFSET 1e+300 is outside the allowed [-1e+06, 1e+06] file units"), std::string::npos) << e;
  const std::string far = std::string(kHeader) + Replace(kMotion, "1 0 0 0 0 0 0 10 0", "1e30 0 0 0 0 0 0 10 0");
  const std::string f = ImportError("far_root.bvh", far);
  EXPECT_NE(f.find("frame 1: root position: (1e+30, 0, 0) is outside the allowed"), std::string::npos) << f;
}

}  // namespace
}  // namespace vbc
