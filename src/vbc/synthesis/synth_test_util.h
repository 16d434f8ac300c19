// Shared by the synth_test files (synth_test.cc, synth_deghost_test.cc, synth_compositing_test.cc,
// synth_input_test.cc): the small studio capture the whole suite is built on (SynthTest) and the
// image helpers more than one of them uses.
#pragma once

#include "vbc/synthesis/synth.h"

#include <gtest/gtest.h>

#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vbc/actor/sample_actor.h"
#include "vbc/body/skinning.h"
#include "vbc/camera/calibration_io.h"
#include "vbc/database/catalog.h"
#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/ground_truth.h"
#include "vbc/query/query.h"
#include "vbc/raster/rasterizer.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth_command.h"
#include "vbc/util/exception.h"
#include "vbc/util/test_paths.h"

namespace vbc::synth_test {

namespace fs = std::filesystem;

// The typed plan of a plan's JSON; the tests' hand-made plans hold only their frames, so the
// format and version are added when missing, and the frame count is set.
inline vbc::Plan PlanOf(Json json) {
  if (!json.contains("format")) json["format"] = "vbc-plan";
  if (!json.contains("version")) json["version"] = kPlanFormatVersion;
  // Plans cut to a few frames: synthesis reads the frames alone, so the sequences and
  // transitions (whose target ranges a cut leaves outside the plan) are dropped.
  json["summary"]["frames"] = json["frames"].size();
  json.erase("sequences");
  json.erase("transitions");
  return PlanFromJson(json, "plan");
}

inline const fs::path kBoxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";
inline constexpr int kWidth = 320, kHeight = 240;
inline constexpr int kQueryFrames = 60;

// A ring of 5 cameras around the studio centre at two heights.
std::vector<Camera> SmallRig();

// The actor posed and rasterized in a camera (labels = body parts, depth, coverage at 2x2).
RasterBuffers RenderPose(const Actor& actor, const Pose& pose, const Camera& camera, int supersample);

cv::Mat LabelImage(const RasterBuffers& b);

bool IsTorso(uint8_t l);

cv::Mat ReadRgba(const fs::path& file);

std::string FrameName(int t);

// Pixels where green clearly dominates (the planted ghost's colour, also after bilinear sampling).
int CountGreen(const cv::Mat& bgr, const cv::Mat& where);

void CopyFolder(const fs::path& from, const fs::path& to);

class SynthTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!fs::exists(SampleActorOptions{}.mesh_file) || !fs::exists(kBoxing)) return;
    dir_ = new fs::path(testing::TempDir("synth"));
    fs::remove_all(*dir_);
    fs::create_directories(*dir_);
    actor_ = new Actor(BuildSampleActor(SampleActorOptions{}, nullptr));

    // Capture: 3 motions x 20 frames x 5 cameras.
    WriteCamerasJson(*dir_ / "rig.json", SmallRig());
    CaptureOptions capture;
    capture.rig = (*dir_ / "rig.json").string();
    capture.motions = {"builtin:walk", "builtin:wave", "builtin:punch"};
    capture.frames = "20";
    capture.fps = 30;
    capture.quiet = true;
    CaptureDatabase(capture, *actor_, *dir_ / "db");

    // Query: 60 frames of boxing, orbit camera.
    QueryCreateOptions qo;
    qo.fps = 30;
    qo.width = kWidth;
    qo.height = kHeight;
    qo.frames = fmt::format("60:{}", 60 + kQueryFrames);
    WriteQuery(*dir_ / "query.json", CreateQuery(qo, *actor_, kBoxing, "orbit"));

    RetrieveCommandOptions ro;
    ro.database = *dir_ / "db";
    ro.query = *dir_ / "query.json";
    ro.output = *dir_ / "plan.json";
    ro.quiet = true;
    RunRetrieve(ro);

    GroundTruthOptions go;
    go.write_video = false;
    go.quiet = true;
    RenderGroundTruth(go, *actor_, ReadQuery(*dir_ / "query.json"), *dir_ / "gt");

    // The reference: every frame in full mode on 2 threads.
    full_summary_ = new Json(RunSynth(SynthCommand("full", "", 2)));
  }
  static void TearDownTestSuite() {
    delete full_summary_;
    delete actor_;
    delete dir_;
  }
  void SetUp() override {
    if (actor_ == nullptr) GTEST_SKIP() << "human.zae or Boxing_Toes.bvh absent (install assimp-testmodels)";
  }

  // RunSynth over the fixture's plan, composited over the ground truth's backdrop.
  static SynthCommandOptions SynthCommand(const std::string& out, const std::string& frames, int threads,
                                          SynthMode mode = SynthMode::kFull) {
    SynthCommandOptions o;
    o.plan = *dir_ / "plan.json";
    o.output = *dir_ / out;
    o.background = (*dir_ / "gt" / "backdrop").string();
    o.frames = frames;
    o.threads = threads;
    o.synth.mode = mode;
    o.write_video = false;
    o.quiet = true;
    fs::remove_all(o.output);
    return o;
  }
  static Json Plan() { return ReadJsonFile(*dir_ / "plan.json"); }
  // The plan cut to its target frame t alone, as frame 0; without its transition window unless
  // `keep_transition`. FrameQuery(t) is the query cut the same way.
  static Json FramePlan(int t, bool keep_transition = false) {
    Json plan = Plan();
    plan["frames"] = Json::array({plan["frames"][t]});
    plan["frames"][0]["target"] = 0;
    if (!keep_transition) plan["frames"][0]["transition"] = nullptr;
    return plan;
  }
  static QueryEvaluation FrameQuery(int t) {
    QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
    eval.frames = {eval.frames[t]};
    return eval;
  }
  static fs::path WritePlan(const Json& plan, const std::string& name) {
    const fs::path file = *dir_ / name;
    WriteJsonFile(file, plan);
    return file;
  }
  // The database image file of a plan source reference.
  static fs::path ImageFile(const fs::path& db, const Json& ref) {
    return db / "images" / ref["db_sequence"].get<std::string>() / ref["camera"].get<std::string>() /
           fmt::format("{:06d}.png", ref["frame"].get<int>());
  }

  static fs::path* dir_;
  static Actor* actor_;
  static Json* full_summary_;
};

}  // namespace vbc::synth_test
