// Bad BVH input: each malformed file gives an InputError naming the file, the line and the problem.
#include "vbc/motion/bvh_validate.h"

#include <gtest/gtest.h>

#include "vbc/motion/motion_import.h"
#include "vbc/motion/motion_test_util.h"
#include "vbc/util/exception.h"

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

}  // namespace
}  // namespace vbc
