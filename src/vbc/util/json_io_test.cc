#include "vbc/util/json_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

using ::testing::HasSubstr;

TEST(JsonIo, BadJsonNamesFileAndPosition) {
  const fs::path path = testing::TempDir("json") / "bad.json";
  WriteBytesAtomically(path, "{\"a\": 1,, }");
  try {
    ReadJsonFile(path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos);
  }
}

TEST(JsonIo, TypedFieldErrors) {
  const Json j = {{"n", "text"}};
  EXPECT_THROW(GetJsonField<int>(j, "n", "x.json"), InputError);
  EXPECT_THROW(GetJsonField<int>(j, "missing", "x.json"), InputError);
  EXPECT_EQ(GetJsonField<std::string>(j, "n", "x.json"), "text");
}

TEST(JsonIo, FieldOrFallsBackAndNamesTheFileOnAWrongType) {
  const Json j = {{"frames", 5}, {"name", "x"}};
  EXPECT_EQ(GetJsonFieldOr<std::string>(j, "missing", "all", "q.json"), "all");
  EXPECT_EQ(GetJsonFieldOr<std::string>(j, "name", "", "q.json"), "x");
  const std::string message =
      testing::InputErrorMessage([&] { GetJsonFieldOr<std::string>(j, "frames", "", "q.json"); });
  EXPECT_THAT(message, HasSubstr("q.json: field 'frames'"));
}

// get<int>() wrapped 4294967456 to 160 (issue 26): the checked reader names the value and range.
TEST(JsonIo, CheckedIntegersRefuseOutOfRangeAndNonIntegralValues) {
  const Json j = Json::parse(R"({"w": 640, "big": 4294967456, "huge": 18446744073709551615,
                                 "neg": -3, "half": 2.5, "whole": 7.0, "text": "640"})");
  EXPECT_EQ(GetJsonInt(j, "w", "q.json", 1, 16384), 640);
  EXPECT_EQ(GetJsonInt(j, "whole", "q.json", 1, 16384), 7);
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "big", "q.json", 1, 16384); }),
              HasSubstr("q.json: field 'big': 4294967456 is outside the allowed range [1, 16384]"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "huge", "q.json", 1, 16384); }),
              HasSubstr("18446744073709551615 is outside"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "neg", "q.json", 0, 10); }),
              HasSubstr("-3 is outside the allowed range [0, 10]"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "half", "q.json", 0, 10); }),
              HasSubstr("2.5 is not an integer"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "text", "q.json", 0, 10); }),
              HasSubstr("an integer in [0, 10] expected, found \"640\" (string)"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonInt(j, "absent", "q.json", 0, 10); }),
              HasSubstr("missing field 'absent'"));
}

TEST(JsonIo, CheckedNumbersRefuseOutOfRangeValues) {
  const Json j = Json::parse(R"({"fps": 30, "w": 0.25, "big": 1e308, "text": "x"})");
  EXPECT_EQ(GetJsonNumber(j, "fps", "q.json", 0.01, 1000), 30.0);
  EXPECT_EQ(JsonToNumber(j["w"], "p.json", "frames[0].partner_weight", 0, 1), 0.25);
  EXPECT_THAT(
      testing::InputErrorMessage(
          [&] { JsonToNumber(j["big"], "p.json", "frames[0].partner_weight", 0, 1); }),
      HasSubstr(
          "p.json: field 'frames[0].partner_weight': 1e+308 is outside the allowed range [0, 1]"));
  EXPECT_THAT(testing::InputErrorMessage([&] { GetJsonNumber(j, "text", "q.json", 0, 1); }),
              HasSubstr("a number in [0, 1] expected"));
}

}  // namespace
}  // namespace vbc
