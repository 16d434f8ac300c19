// The sample actor for tests: built once per test program (about a second), shared by every
// fixture that derives from SampleActorTest, and skipped cleanly where Debian's human.zae
// (assimp-testmodels) is absent.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "vbc/actor/sample_actor.h"

namespace vbc::testing {

// The sample actor (actor/sample_actor.h) with default options, built on first use; null when its
// mesh file is absent.
inline const Actor* SampleActorOrNull() {
  static const std::unique_ptr<const Actor> actor = []() -> std::unique_ptr<const Actor> {
    if (!std::filesystem::exists(SampleActorOptions{}.mesh_file)) return nullptr;
    return std::make_unique<const Actor>(BuildSampleActor(SampleActorOptions{}, nullptr));
  }();
  return actor.get();
}

// A fixture whose tests use the sample actor as `*actor_`. A derived SetUp() calls
// SampleActorTest::SetUp() first and returns when IsSkipped().
class SampleActorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { actor_ = SampleActorOrNull(); }
  void SetUp() override {
    if (actor_ == nullptr) GTEST_SKIP() << "human.zae absent (install assimp-testmodels)";
  }
  static inline const Actor* actor_ = nullptr;
};

}  // namespace vbc::testing
