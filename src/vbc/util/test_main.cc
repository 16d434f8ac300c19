// gtest main for every vbc test: fixed seeds, warnings-only logging.
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <random>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  std::srand(12345);
  spdlog::set_level(spdlog::level::warn);
  return RUN_ALL_TESTS();
}
