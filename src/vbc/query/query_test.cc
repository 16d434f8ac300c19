#include "vbc/query/query.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <functional>
#include <vector>

#include "vbc/actor/sample_actor.h"
#include "vbc/actor/sample_actor_test_fixture.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;

const fs::path kBoxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";

class QueryTest : public testing::SampleActorTest {
 protected:
  void SetUp() override {
    SampleActorTest::SetUp();
    if (!IsSkipped() && !fs::exists(kBoxing)) GTEST_SKIP() << "Boxing_Toes.bvh absent (install assimp-testmodels)";
  }
};

// Every joint of every frame projects inside the image, in front of the camera.
void ExpectActorInFrame(const QueryEvaluation& eval, const Actor& actor) {
  for (const QueryFrame& f : eval.frames) {
    for (const Rigid3d& t : ForwardKinematics(actor.skeleton, f.pose)) {
      Vec2d px;
      ASSERT_TRUE(f.camera.Project(t.translation(), &px)) << "frame " << f.index;
      EXPECT_GE(px.x(), 0);
      EXPECT_LT(px.x(), f.camera.width);
      EXPECT_GE(px.y(), 0);
      EXPECT_LT(px.y(), f.camera.height) << "frame " << f.index;
    }
  }
}

TEST_F(QueryTest, OrbitAndFixedPresetsKeepTheActorInFrame) {
  QueryCreateOptions options;
  options.width = 640;
  options.height = 480;
  options.frames = "0:120";
  for (const char* preset : {"orbit", "fixed", "dolly"}) {
    const Query q = CreateQuery(options, *actor_, kBoxing, preset);
    const QueryEvaluation eval = EvaluateQuery(q, *actor_);
    EXPECT_EQ(eval.frames.size(), 120u) << preset;
    ExpectActorInFrame(eval, *actor_);
  }
  // The whole clip too (the actor travels).
  options.frames = "";
  options.fps = 10;
  const Query q = CreateQuery(options, *actor_, kBoxing, "orbit");
  ExpectActorInFrame(EvaluateQuery(q, *actor_), *actor_);
}

TEST_F(QueryTest, JsonRoundTripAndOrbitMovesTheCamera) {
  QueryCreateOptions options;
  options.frames = "0:90";
  const Query q = CreateQuery(options, *actor_, kBoxing, "orbit");
  const fs::path path = testing::TempDir("query") / "q.json";
  WriteQuery(path, q);
  const Query back = ReadQuery(path);
  EXPECT_EQ(back.ToJson(), q.ToJson());
  const QueryEvaluation eval = EvaluateQuery(back, *actor_);
  // One turn over the clip: halfway round, the camera is across the circle.
  EXPECT_GT((eval.frames.front().camera.CenterInWorld() - eval.frames[45].camera.CenterInWorld()).norm(), 2.0);
  EXPECT_FALSE(eval.camera_path_held);
}

TEST_F(QueryTest, ShortCameraPathHoldsItsEnd) {
  QueryCreateOptions options;
  options.frames = "0:90";
  Query q = CreateQuery(options, *actor_, kBoxing, "orbit");
  OrbitPathOptions orbit = q.camera_path.orbit_options();
  orbit.duration_s = 0.5;  // the motion lasts 2 s
  q.camera_path = CameraPath::Orbit(orbit);
  const QueryEvaluation eval = EvaluateQuery(q, *actor_);
  EXPECT_TRUE(eval.camera_path_held);
  EXPECT_NEAR((eval.frames[60].camera.CenterInWorld() - eval.frames[89].camera.CenterInWorld()).norm(), 0, 1e-9);
}

TEST_F(QueryTest, ACalibratedCameraIsSeenFromAtEveryFrame) {
  QueryCreateOptions options;
  options.frames = "0:10";
  options.width = 320;
  options.height = 240;
  Query q = CreateQuery(options, *actor_, kBoxing, "orbit");
  Camera camera = LookAtCamera("held_out", Vec3d(0.5, 1.2, 3.5), Vec3d(0, 1, 0), Vec3d::UnitY(), 45, 320, 240);
  camera.cx += 7;  // a real camera's principal point is off the centre
  q.camera = camera;
  const fs::path path = testing::TempDir("query_camera") / "q.json";
  WriteQuery(path, q);
  const Query back = ReadQuery(path);
  ASSERT_TRUE(back.camera.has_value());
  EXPECT_EQ(back.ToJson(), q.ToJson());
  const QueryEvaluation eval = EvaluateQuery(back, *actor_);
  for (const QueryFrame& f : eval.frames) {
    EXPECT_NEAR(f.camera.cx, camera.cx, 1e-9);
    EXPECT_LT((f.camera.CenterInWorld() - camera.CenterInWorld()).norm(), 1e-9);
  }
  EXPECT_FALSE(eval.camera_path_held);
  // Its size must be the query's, and it must be undistorted.
  Query other = q;
  other.width = 640;
  EXPECT_THROW(other.Check("q"), InputError);
  other = q;
  other.camera->dist[0] = 0.1;
  EXPECT_THROW(other.Check("q"), InputError);
}

TEST(Query, BadFilesNameTheProblem) {
  const fs::path dir = testing::TempDir("query_bad");
  WriteJsonFile(dir / "other.json", Json{{"format", "something"}});
  EXPECT_THROW(ReadQuery(dir / "other.json"), InputError);
  WriteJsonFile(dir / "newer.json", Json{{"format", "vbc-query"}, {"version", 7}});
  try {
    ReadQuery(dir / "newer.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos);
  }
  EXPECT_THROW(QueryCameraPresetFromString("spiral"), InputError);
}

// Each case went wrong before issue 26: width 4294967456 rendered 160 px wide, fps 1e6 made
// retrieval grow without bound, fps 1e308 ended in an internal vector error, 100000x100000 failed
// only at allocation, a huge frame number meant all frames, and "frames": 5 gave an internal JSON
// error without the file's name.
TEST(Query, ValuesOutsideTheLimitsNameTheFileFieldValueAndRange) {
  const fs::path dir = testing::TempDir("query_limits");
  Query good;
  good.motion_file = kBoxing;
  const Json json = good.ToJson();
  struct Case {
    std::function<void(Json*)> edit;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](Json* j) { (*j)["width"] = 4294967456u; }, "field 'width': 4294967456 is outside the allowed range [1, 16384]"},
      {[](Json* j) { (*j)["height"] = -480; }, "field 'height': -480 is outside the allowed range [1, 16384]"},
      {[](Json* j) { (*j)["width"] = 100000, (*j)["height"] = 100000; }, "field 'width': 100000 is outside"},
      {[](Json* j) { (*j)["fps"] = 1e6; }, "field 'fps': 1000000.0 is outside the allowed range [0.01, 1000]"},
      {[](Json* j) { (*j)["fps"] = 1e308; }, "field 'fps': 1e+308 is outside the allowed range [0.01, 1000]"},
      {[](Json* j) { (*j)["motion"]["frames"] = "0:99999999999999999999"; },
       "motion.frames: '0:99999999999999999999': '99999999999999999999' is outside the allowed [0, 1000000]"},
      {[](Json* j) { (*j)["motion"]["frames"] = 5; }, "field 'frames': wrong type"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    Json j = json;
    cases[i].edit(&j);
    const fs::path file = dir / fmt::format("case{}.json", i);
    WriteJsonFile(file, j);
    const std::string message = testing::InputErrorMessage([&] { ReadQuery(file); });
    EXPECT_NE(message.find(file.string()), std::string::npos) << message;
    EXPECT_NE(message.find(cases[i].expected), std::string::npos) << cases[i].expected << " not in: " << message;
  }
  EXPECT_NO_THROW(ReadQuery((WriteJsonFile(dir / "good.json", json), dir / "good.json")));
}

}  // namespace
}  // namespace vbc
