#include "vbc/camera/camera_path.h"

#include <gtest/gtest.h>

#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

std::vector<CameraKeyframe> SomeKeyframes() {
  // Uneven time gaps and a fov that rises and falls.
  return {{0.0, Vec3d(0, 1.5, 4), Vec3d(0, 1, 0), 40},
          {1.0, Vec3d(2, 1.8, 3), Vec3d(0.2, 1.1, 0), 35},
          {3.5, Vec3d(4, 1.2, -1), Vec3d(0.5, 0.9, 0.1), 60},
          {4.0, Vec3d(3, 2.0, -3), Vec3d(0.3, 1.0, -0.2), 50}};
}

template <typename F>
void ExpectInputError(const F& f, const std::vector<std::string>& parts) {
  try {
    f();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    for (const std::string& part : parts)
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
          << "message lacks '" << part << "': " << e.what();
  }
}

void ExpectSamePaths(const CameraPath& a, const CameraPath& b) {
  EXPECT_EQ(a.preset(), b.preset());
  EXPECT_EQ(a.StartTime(), b.StartTime());
  EXPECT_EQ(a.EndTime(), b.EndTime());
  for (int i = 0; i <= 20; ++i) {
    const double t = a.StartTime() + (a.EndTime() - a.StartTime()) * i / 20.0;
    const CameraKeyframe pa = a.Evaluate(t), pb = b.Evaluate(t);
    EXPECT_LT((pa.position_in_world - pb.position_in_world).norm(), 1e-12) << "t " << t;
    EXPECT_LT((pa.target_in_world - pb.target_in_world).norm(), 1e-12) << "t " << t;
    EXPECT_NEAR(pa.vertical_fov_deg, pb.vertical_fov_deg, 1e-12) << "t " << t;
  }
}

TEST(CameraPathTest, PresetNamesRoundTripAndListAcceptedOnError) {
  for (CameraPathPreset p : {CameraPathPreset::kKeyframes, CameraPathPreset::kFixed,
                             CameraPathPreset::kOrbit, CameraPathPreset::kDolly})
    EXPECT_EQ(CameraPathPresetFromString(ToString(p)), p);
  EXPECT_EQ(CameraPathPresetFromString(" Orbit "), CameraPathPreset::kOrbit);
  ExpectInputError([] { CameraPathPresetFromString("spiral", "--camera-path"); },
                   {"--camera-path", "spiral", "keyframes, fixed, orbit, dolly"});
}

TEST(CameraPathTest, PassesThroughKeyframesAtTheirTimes) {
  const std::vector<CameraKeyframe> keyframes = SomeKeyframes();
  const CameraPath path = CameraPath::FromKeyframes(keyframes);
  EXPECT_EQ(path.StartTime(), 0.0);
  EXPECT_EQ(path.EndTime(), 4.0);
  for (const CameraKeyframe& k : keyframes) {
    const CameraKeyframe p = path.Evaluate(k.time_s);
    EXPECT_LT((p.position_in_world - k.position_in_world).norm(), 1e-12) << "t " << k.time_s;
    EXPECT_LT((p.target_in_world - k.target_in_world).norm(), 1e-12) << "t " << k.time_s;
    EXPECT_NEAR(p.vertical_fov_deg, k.vertical_fov_deg, 1e-12) << "t " << k.time_s;
  }
  // Clamped outside the time range.
  EXPECT_LT((path.Evaluate(-3).position_in_world - keyframes.front().position_in_world).norm(),
            1e-12);
  EXPECT_LT((path.Evaluate(9).position_in_world - keyframes.back().position_in_world).norm(),
            1e-12);
  EXPECT_EQ(path.Evaluate(9).time_s, 4.0);
}

TEST(CameraPathTest, IsC1Smooth) {
  const CameraPath path = CameraPath::FromKeyframes(SomeKeyframes());
  const double h = 1e-6;
  // One-sided velocities agree at every keyframe (incl. the clamped ends, where both are zero)
  // and at points in between; a C0-only spline would differ by O(1) at keyframes.
  for (double t : {0.0, 0.4, 1.0, 2.2, 3.5, 3.8, 4.0}) {
    const CameraKeyframe before = path.Evaluate(t - h), at = path.Evaluate(t),
                         after = path.Evaluate(t + h);
    const Vec3d v_left = (at.position_in_world - before.position_in_world) / h;
    const Vec3d v_right = (after.position_in_world - at.position_in_world) / h;
    EXPECT_LT((v_left - v_right).norm(), 1e-3) << "position velocity jumps at t " << t;
    const Vec3d w_left = (at.target_in_world - before.target_in_world) / h;
    const Vec3d w_right = (after.target_in_world - at.target_in_world) / h;
    EXPECT_LT((w_left - w_right).norm(), 1e-3) << "target velocity jumps at t " << t;
    const double f_left = (at.vertical_fov_deg - before.vertical_fov_deg) / h;
    const double f_right = (after.vertical_fov_deg - at.vertical_fov_deg) / h;
    EXPECT_NEAR(f_left, f_right, 1e-2) << "fov rate jumps at t " << t;
  }
  // Interior keyframe velocity is the Catmull-Rom tangent (non-zero), ends are at rest.
  const CameraKeyframe a = path.Evaluate(1.0 - h), b = path.Evaluate(1.0 + h);
  EXPECT_GT((b.position_in_world - a.position_in_world).norm() / (2 * h), 0.5);
  const CameraKeyframe e = path.Evaluate(h);
  EXPECT_LT((e.position_in_world - SomeKeyframes()[0].position_in_world).norm() / h, 1e-3);
}

TEST(CameraPathTest, FovStaysWithinItsKeyframes) {
  const CameraPath path = CameraPath::FromKeyframes(SomeKeyframes());
  for (int i = 0; i <= 400; ++i) {
    const double t = 4.0 * i / 400;
    const double fov = path.Evaluate(t).vertical_fov_deg;
    EXPECT_GE(fov, 35.0 - 1e-12) << "t " << t;
    EXPECT_LE(fov, 60.0 + 1e-12) << "t " << t;
  }
}

TEST(CameraPathTest, FixedStaysPut) {
  FixedPathOptions options;
  options.position_in_world = Vec3d(1, 2, 3);
  options.target_in_world = Vec3d(0, 1, 0);
  options.vertical_fov_deg = 30;
  const CameraPath path = CameraPath::Fixed(options);
  EXPECT_EQ(path.preset(), CameraPathPreset::kFixed);
  for (double t : {-1.0, 0.0, 5.0}) {
    const Camera camera = path.CameraAt(t, 320, 240);
    EXPECT_LT((camera.CenterInWorld() - options.position_in_world).norm(), 1e-12);
    EXPECT_NEAR(VerticalFovDeg(camera), 30, 1e-9);
  }
}

TEST(CameraPathTest, OrbitKeepsItsDistanceAndLooksAtTheCentre) {
  OrbitPathOptions options;
  options.center_in_world = Vec3d(0.5, 1.0, -0.3);
  options.radius_m = 2.5;
  options.height_m = 0.8;
  options.turns = 1.5;
  options.duration_s = 6.0;
  options.start_angle_deg = 0;
  const CameraPath path = CameraPath::Orbit(options);
  const double distance = std::hypot(options.radius_m, options.height_m);
  for (int i = 0; i <= 60; ++i) {
    const double t = options.duration_s * i / 60;
    const Camera camera = path.CameraAt(t, 640, 480);
    const Vec3d offset = camera.CenterInWorld() - options.center_in_world;
    EXPECT_NEAR(offset.norm(), distance, 1e-9) << "t " << t;
    EXPECT_NEAR(offset.y(), options.height_m, 1e-9) << "t " << t;
    Vec2d pixel;
    ASSERT_TRUE(camera.Project(options.center_in_world, &pixel));
    EXPECT_NEAR(pixel.x(), camera.cx, 1e-6);
    EXPECT_NEAR(pixel.y(), camera.cy, 1e-6);
  }
  // Starts on +Z of the centre; a quarter turn later (1/6 of 1.5 turns) it is on +X.
  const Vec3d start = path.Evaluate(0).position_in_world - options.center_in_world;
  EXPECT_NEAR(start.z(), options.radius_m, 1e-12);
  const Vec3d quarter = path.Evaluate(1.0).position_in_world - options.center_in_world;
  EXPECT_NEAR(quarter.x(), options.radius_m, 1e-12);
  EXPECT_NEAR(quarter.z(), 0, 1e-12);
}

TEST(CameraPathTest, DollyMovesAlongItsLine) {
  DollyPathOptions options;
  options.target_in_world = Vec3d(0, 1, 0);
  options.direction = Vec3d(1, 0.5, 2);
  options.start_distance_m = 6;
  options.end_distance_m = 2;
  options.duration_s = 4;
  const CameraPath path = CameraPath::Dolly(options);
  const Vec3d dir = options.direction.normalized();
  double previous = 1e9;
  for (int i = 0; i <= 40; ++i) {
    const double t = options.duration_s * i / 40;
    const Vec3d offset = path.Evaluate(t).position_in_world - options.target_in_world;
    EXPECT_LT(offset.cross(dir).norm(), 1e-12) << "off the line at t " << t;
    EXPECT_LE(offset.norm(), previous + 1e-12) << "not monotone at t " << t;
    previous = offset.norm();
  }
  EXPECT_NEAR((path.Evaluate(0).position_in_world - options.target_in_world).norm(), 6, 1e-12);
  EXPECT_NEAR((path.Evaluate(4).position_in_world - options.target_in_world).norm(), 2, 1e-12);
  // Eased: halfway in time is halfway in distance (the Hermite ease is symmetric).
  EXPECT_NEAR((path.Evaluate(2).position_in_world - options.target_in_world).norm(), 4, 1e-12);
}

TEST(CameraPathTest, JsonRoundTripForEveryPreset) {
  const std::filesystem::path dir = testing::TempDir("camera_path");
  OrbitPathOptions orbit;
  orbit.turns = -2;
  orbit.start_angle_deg = 33;
  DollyPathOptions dolly;
  dolly.vertical_fov_deg = 25;
  const std::vector<CameraPath> paths = {CameraPath::FromKeyframes(SomeKeyframes()),
                                         CameraPath::Fixed({}), CameraPath::Orbit(orbit),
                                         CameraPath::Dolly(dolly)};
  for (const CameraPath& path : paths) {
    SCOPED_TRACE(ToString(path.preset()));
    const auto file = dir / (ToString(path.preset()) + ".json");
    WriteCameraPath(file, path);
    const CameraPath back = ReadCameraPath(file);
    ExpectSamePaths(path, back);
    EXPECT_EQ(back.ToJson(), path.ToJson());
  }
}

TEST(CameraPathTest, BadInputIsReported) {
  ExpectInputError([] { CameraPath::FromKeyframes({}, "path.json"); }, {"path.json", "keyframe"});

  std::vector<CameraKeyframe> keyframes = SomeKeyframes();
  keyframes[2].time_s = keyframes[1].time_s;
  ExpectInputError([&] { CameraPath::FromKeyframes(keyframes, "path.json"); },
                   {"path.json", "keyframe 2", "increase"});

  keyframes = SomeKeyframes();
  keyframes[1].vertical_fov_deg = 179;
  ExpectInputError([&] { CameraPath::FromKeyframes(keyframes); }, {"keyframe 1", "(1, 179)"});
  keyframes[1].vertical_fov_deg = 1;
  ExpectInputError([&] { CameraPath::FromKeyframes(keyframes); }, {"keyframe 1", "(1, 179)"});

  keyframes = SomeKeyframes();
  keyframes[3].position_in_world.x() = std::nan("");
  ExpectInputError([&] { CameraPath::FromKeyframes(keyframes); }, {"keyframe 3", "finite"});

  keyframes = SomeKeyframes();
  keyframes[0].target_in_world = keyframes[0].position_in_world;
  ExpectInputError([&] { CameraPath::FromKeyframes(keyframes); }, {"keyframe 0", "target"});

  OrbitPathOptions orbit;
  orbit.radius_m = 0;
  ExpectInputError([&] { CameraPath::Orbit(orbit); }, {"radius_m"});

  const std::string source = "p.json";
  ExpectInputError(
      [&] {
        CameraPath::FromJson(Json{{"type", "spiral"}}, source);
      },
      {"p.json", "spiral", "orbit"});
  ExpectInputError(
      [&] {
        CameraPath::FromJson(Json{{"type", "orbit"}, {"orbit", {{"radius", 2}}}}, source);
      },
      {"p.json", "unknown field 'radius'", "radius_m"});
  ExpectInputError(
      [&] {
        CameraPath::FromJson(Json{{"type", "orbit"}, {"orbit", {{"duration_s", -1}}}}, source);
      },
      {"p.json", "duration_s"});
  ExpectInputError(
      [&] {
        CameraPath::FromJson(Json{{"type", "keyframes"}}, source);
      },
      {"p.json", "missing field 'keyframes'"});
  ExpectInputError(
      [&] {
        CameraPath::FromJson(Json{{"type", "keyframes"}, {"keyframes", Json::array()}}, source);
      },
      {"p.json", "at least one keyframe"});
}

}  // namespace
}  // namespace vbc
