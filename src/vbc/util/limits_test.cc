#include "vbc/util/limits.h"

#include <gtest/gtest.h>

#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

TEST(Limits, ImageSizeNamesSourceFieldValueAndRange) {
  CheckImageSize("q.json", "width/height", 640, 480);
  CheckImageSize("q.json", "width/height", kMaxImageSide, kMaxImageSide);
  const std::string message =
      testing::InputErrorMessage([] { CheckImageSize("q.json", "width/height", 100000, 100000); });
  EXPECT_NE(message.find("q.json: width/height: image size 100000x100000 is outside the allowed "
                         "1x1 to 16384x16384"),
            std::string::npos)
      << message;
  EXPECT_NE(testing::InputErrorMessage([] { CheckImageSize("q", "size", 0, 10); }), "");
}

TEST(Limits, FrameRateNamesSourceFieldValueAndRange) {
  CheckFrameRate("q.json", "fps", 30);
  for (double fps : {1e6, 1e308, 0.0, -1.0, 1e-300}) {
    const std::string message =
        testing::InputErrorMessage([&] { CheckFrameRate("q.json", "fps", fps); });
    EXPECT_NE(message.find("q.json: fps: frame rate"), std::string::npos) << message;
    EXPECT_NE(message.find("outside the allowed [0.01, 1000]"), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace vbc
