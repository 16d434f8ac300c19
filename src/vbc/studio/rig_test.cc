#include "vbc/studio/rig.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "vbc/camera/calibration_io.h"
#include "vbc/studio/studio_test_util.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

// Box of the actor at rest, standing at the origin; or a 1.7 m stand-in without the sample mesh.
AlignedBox3 ActorBox() {
  AlignedBox3 box;
  if (const Actor* actor = testing::StudioSampleActor()) {
    for (const Vec3f& p : actor->mesh.positions) box.Extend(p.cast<double>());
  } else {
    box.Extend(Vec3d(-0.8, 0, -0.2));
    box.Extend(Vec3d(0.8, 1.7, 0.2));
  }
  return box;
}

TEST(Rig, PresetNamesRoundTrip) {
  for (RigPreset preset : {RigPreset::kPaper12, RigPreset::kSmall8}) {
    EXPECT_EQ(RigPresetFromString(ToString(preset)), preset);
  }
  EXPECT_EQ(ToString(RigPreset::kPaper12), "paper12");
  EXPECT_EQ(ToString(RigPreset::kSmall8), "small8");
  try {
    RigPresetFromString("paper13");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("paper12, small8"), std::string::npos) << e.what();
  }
  EXPECT_EQ(RigFps(RigPreset::kPaper12), 45);
  EXPECT_EQ(RigFps(RigPreset::kSmall8), 30);
}

TEST(Rig, PresetGeometry) {
  struct Expected {
    RigPreset preset;
    size_t cameras;
    int width, height;
  };
  for (const Expected& e : {Expected{RigPreset::kPaper12, 12, 1296, 972}, Expected{RigPreset::kSmall8, 8, 640, 480}}) {
    const RigOptions options;
    const std::vector<Camera> rig = MakeRig(e.preset, options);
    ASSERT_EQ(rig.size(), e.cameras);
    std::set<std::string> names;
    std::map<double, int> heights;
    for (const Camera& camera : rig) {
      EXPECT_NO_THROW(camera.Check("test"));
      EXPECT_EQ(camera.width, e.width);
      EXPECT_EQ(camera.height, e.height);
      names.insert(camera.name);
      const Vec3d c = camera.CenterInWorld();
      heights[std::round(c.y() * 100) / 100]++;
      EXPECT_NEAR(Vec2d(c.x() - options.target_in_world.x(), c.z() - options.target_in_world.z()).norm(),
                  options.radius_m, 1e-9);
      // Aimed at the target: it projects to the principal point.
      Vec2d pixel;
      ASSERT_TRUE(camera.Project(options.target_in_world, &pixel));
      EXPECT_NEAR(pixel.x(), camera.cx, 1e-6);
      EXPECT_NEAR(pixel.y(), camera.cy, 1e-6);
      EXPECT_FALSE(camera.HasDistortion());
    }
    EXPECT_EQ(names.size(), e.cameras);
    // Two heights, half of the cameras each, interleaved around the circle.
    ASSERT_EQ(heights.size(), 2u);
    EXPECT_EQ(heights.begin()->second, static_cast<int>(e.cameras / 2));
    EXPECT_NEAR(heights.begin()->first, options.low_height_m, 1e-9);
    EXPECT_NEAR(heights.rbegin()->first, options.high_height_m, 1e-9);
    EXPECT_NE(rig[0].CenterInWorld().y(), rig[1].CenterInWorld().y());
  }
}

TEST(Rig, EveryPresetCameraSeesTheActor) {
  const AlignedBox3 box = ActorBox();
  // A 1.8 m actor with raised arms (2.3 m) in the middle of the studio fits entirely.
  AlignedBox3 raised;
  raised.Extend(Vec3d(-0.35, 0, -0.3));
  raised.Extend(Vec3d(0.35, 2.3, 0.3));
  for (RigPreset preset : {RigPreset::kPaper12, RigPreset::kSmall8}) {
    const std::vector<Camera> rig = MakeRig(preset);
    EXPECT_NO_THROW(CheckRigSeesActor(rig, box, ToString(preset), 1.0));
    for (const Camera& camera : rig) {
      EXPECT_EQ(FractionInsideImage(camera, BoxCornersAndCenter(raised)), 1.0) << camera.name;
    }
  }
}

TEST(Rig, LoadRigFromPresetOrFile) {
  const std::vector<Camera> preset = LoadRig("small8");
  ASSERT_EQ(preset.size(), 8u);
  const auto path = testing::TempDir("studio_rig") / "cameras.json";
  WriteCamerasJson(path, MakeRig(RigPreset::kPaper12));
  const std::vector<Camera> loaded = LoadRig(path.string());
  ASSERT_EQ(loaded.size(), 12u);
  EXPECT_EQ(loaded[5].name, "cam05");
  EXPECT_NEAR(loaded[5].fx, MakeRig(RigPreset::kPaper12)[5].fx, 1e-6);
  try {
    LoadRig("/nonexistent/rig.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("paper12"), std::string::npos) << e.what();
  }
}

TEST(Rig, CamerasThatDoNotSeeTheActorAreNamed) {
  // A rig file in which two cameras look away from the actor and one is too far off to the side.
  std::vector<Camera> rig = MakeRig(RigPreset::kSmall8);
  const Vec3d away = rig[2].CenterInWorld() * 2;
  rig[2] = LookAtCamera("looks_away", rig[2].CenterInWorld(), away, Vec3d::UnitY(), 40, 640, 480);
  rig[5] = LookAtCamera("looks_up", rig[5].CenterInWorld(), rig[5].CenterInWorld() + Vec3d(0.01, 5, 0), Vec3d::UnitZ(), 40, 640, 480);
  rig[6] = LookAtCamera("aside", rig[6].CenterInWorld(), Vec3d(0, 1, 4), Vec3d::UnitY(), 20, 640, 480);
  const auto path = testing::TempDir("studio_rig") / "bad_rig.json";
  WriteCamerasJson(path, rig);
  const std::vector<Camera> loaded = LoadRig(path.string());
  try {
    CheckRigSeesActor(loaded, ActorBox(), path.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find("'looks_away'"), std::string::npos) << message;
    EXPECT_NE(message.find("'looks_up'"), std::string::npos) << message;
    EXPECT_NE(message.find("'aside'"), std::string::npos) << message;
    EXPECT_EQ(message.find("'cam00'"), std::string::npos) << message;
    EXPECT_NE(message.find("3 of 8 cameras"), std::string::npos) << message;
  }
}

TEST(Rig, OptionsCheck) {
  RigOptions options;
  options.radius_m = 0.1;
  EXPECT_THROW(MakeRig(RigPreset::kSmall8, options), InputError);
  options = RigOptions();
  options.vertical_fov_deg = 50;
  for (const Camera& camera : MakeRig(RigPreset::kSmall8, options)) EXPECT_NEAR(VerticalFovDeg(camera), 50, 1e-9);
}

}  // namespace
}  // namespace vbc
