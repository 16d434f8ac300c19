#include "vbc/util/strings.h"

#include <gtest/gtest.h>

namespace vbc {
namespace {

TEST(Strings, SplitKeepsEmptyFields) {
  EXPECT_EQ(SplitString("0:10:2", ':'), (std::vector<std::string>{"0", "10", "2"}));
  EXPECT_EQ(SplitString("a::b", ':'), (std::vector<std::string>{"a", "", "b"}));
}

TEST(Strings, TrimLowerJoin) {
  EXPECT_EQ(Trim("  x y \t"), "x y");
  EXPECT_EQ(ToLower("LeftArm"), "leftarm");
  EXPECT_EQ(JoinNames({"a", "b"}), "a, b");
}

}  // namespace
}  // namespace vbc
