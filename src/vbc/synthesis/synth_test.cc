// End to end on a small studio capture: the sample actor filmed by 5 cameras at 320x240 (walk,
// wave, punch), a boxing query seen by an orbiting camera, its plan and its ground truth, built once
// for the whole suite. Synthesis is checked for frame independence, deghosting of a planted ghost,
// the three modes against the truth, and clear errors on bad input.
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

namespace vbc {
namespace {

namespace fs = std::filesystem;

const fs::path kBoxing = "/usr/share/assimp/models/BVH/Boxing_Toes.bvh";
constexpr int kWidth = 320, kHeight = 240;
constexpr int kQueryFrames = 60;

// A ring of 5 cameras around the studio centre at two heights.
std::vector<Camera> SmallRig() {
  std::vector<Camera> cameras;
  for (int c = 0; c < 5; ++c) {
    const double a = 2 * M_PI * c / 5;
    const double y = c % 2 == 0 ? 1.2 : 1.8;
    cameras.push_back(LookAtCamera(fmt::format("cam{:02d}", c), Vec3d(3.2 * std::sin(a), y, 3.2 * std::cos(a)),
                                   Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, kWidth, kHeight));
  }
  return cameras;
}

// The actor posed and rasterized in a camera (labels = body parts, depth, coverage at 2x2).
RasterBuffers RenderPose(const Actor& actor, const Pose& pose, const Camera& camera, int supersample) {
  std::vector<Vec3f> positions;
  SkinMesh(actor.mesh.positions, {}, actor.weights, SkinningTransforms(actor.skeleton, pose), &positions, nullptr);
  RasterOptions ro;
  ro.supersample = supersample;
  ro.compute_labels = true;
  ro.compute_coverage = true;
  RasterBuffers b;
  Rasterize(ro, camera, positions, actor.mesh.faces, actor.face_parts, &b);
  return b;
}

cv::Mat LabelImage(const RasterBuffers& b) {
  return cv::Mat(b.height, b.width, CV_8UC1, const_cast<uint8_t*>(b.labels.data())).clone();
}

bool IsArm(uint8_t l) {
  return l >= static_cast<uint8_t>(BodyPart::kLeftUpperArm) && l <= static_cast<uint8_t>(BodyPart::kRightHand);
}
bool IsTorso(uint8_t l) {
  return l == static_cast<uint8_t>(BodyPart::kChest) || l == static_cast<uint8_t>(BodyPart::kAbdomen);
}

// Arm pixels in front of a torso pixel (4-neighbours, a depth jump of more than `jump_m`).
cv::Mat ArmOverTorsoEdge(const RasterBuffers& b, double jump_m) {
  cv::Mat edge = cv::Mat::zeros(b.height, b.width, CV_8UC1);
  for (int y = 1; y + 1 < b.height; ++y) {
    for (int x = 1; x + 1 < b.width; ++x) {
      const int i = b.Index(x, y);
      if (!IsArm(b.labels[i])) continue;
      for (const auto [dx, dy] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}}) {
        const int j = b.Index(x + dx, y + dy);
        if (IsTorso(b.labels[j]) && b.depth[j] - b.depth[i] > jump_m) edge.at<uint8_t>(y, x) = 255;
      }
    }
  }
  return edge;
}

// One query frame: `pose` seen from `from` turned 6 degrees about the studio centre, so that the
// torso beside an arm's occluding edge in `from` is in view.
QueryEvaluation TurnedQuery(const Pose& pose, const Camera& from) {
  const Vec3d centre(0, 0.9, 0);
  const Vec3d eye = from.CenterInWorld();
  const Vec3d turned = centre + Eigen::AngleAxisd(6 * M_PI / 180, Vec3d::UnitY()) * (eye - centre);
  QueryEvaluation query;
  QueryFrame qf;
  qf.pose = pose;
  qf.camera = LookAtCamera("target", turned, centre, Vec3d::UnitY(), 45, kWidth, kHeight);
  query.frames = {qf};
  return query;
}

// Torso pixels (chest, abdomen) of a rendering.
cv::Mat TorsoMask(const RasterBuffers& b) {
  cv::Mat torso = cv::Mat::zeros(b.height, b.width, CV_8UC1);
  for (int y = 0; y < b.height; ++y) {
    for (int x = 0; x < b.width; ++x) torso.at<uint8_t>(y, x) = IsTorso(b.labels[b.Index(x, y)]) ? 255 : 0;
  }
  return torso;
}

cv::Mat ReadRgba(const fs::path& file) {
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty()) << file;
  EXPECT_EQ(m.type(), CV_8UC4) << file;
  return m;
}

std::string FrameName(int t) { return fmt::format("frame_{:06d}.png", t); }

// Pixels where green clearly dominates (the planted ghost's colour, also after bilinear sampling).
int CountGreen(const cv::Mat& bgr, const cv::Mat& where) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (!where.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += p[1] > 120 && p[1] > p[0] + 60 && p[1] > p[2] + 60;
    }
  }
  return n;
}

// PSNR over the actor region as `vbc eval` measures it (vbc/eval/metrics.h: the union of both masks
// dilated by 3 px; MSE over region pixels and channels). Written out here because synth_test links
// the synthesis and pipeline stages only.
double RegionPsnr(const cv::Mat& result, const cv::Mat& result_mask, const cv::Mat& truth, const cv::Mat& truth_mask) {
  cv::Mat region;
  cv::dilate((result_mask > 0) | (truth_mask > 0), region, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  double sum = 0;
  int64_t n = 0;
  for (int y = 0; y < result.rows; ++y) {
    for (int x = 0; x < result.cols; ++x) {
      if (!region.at<uint8_t>(y, x)) continue;
      for (int k = 0; k < 3; ++k) {
        const double d = result.at<cv::Vec3b>(y, x)[k] - truth.at<cv::Vec3b>(y, x)[k];
        sum += d * d;
      }
      n += 3;
    }
  }
  EXPECT_GT(n, 0);
  return 10 * std::log10(255.0 * 255.0 / (sum / std::max<int64_t>(n, 1)));
}

// Actor pixels (alpha > 0) that are nearly black where the truth is bright.
int BlackWhereTruthIsNot(const cv::Mat& bgr, const cv::Mat& alpha, const cv::Mat& truth) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      if (!alpha.at<uint8_t>(y, x)) continue;
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x), q = truth.at<cv::Vec3b>(y, x);
      n += p[0] + p[1] + p[2] < 40 && q[0] + q[1] + q[2] > 200;
    }
  }
  return n;
}

void CopyFolder(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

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
  static Json Plan() { return ReadPlanJson(*dir_ / "plan.json"); }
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
fs::path* SynthTest::dir_ = nullptr;
Actor* SynthTest::actor_ = nullptr;
Json* SynthTest::full_summary_ = nullptr;

TEST_F(SynthTest, FramesRenderedAloneEqualTheSameFramesOfAFullRun) {
  EXPECT_EQ((*full_summary_)["frames"], kQueryFrames);
  const Json part = RunSynth(SynthCommand("part", "40:60", 1));
  EXPECT_EQ(part["frames"], 20);
  int compared = 0;
  for (int t = 40; t < 60; ++t) {
    const cv::Mat a = ReadRgba(*dir_ / "full" / FrameName(t));
    const cv::Mat b = ReadRgba(*dir_ / "part" / FrameName(t));
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0) << "frame " << t;
    ++compared;
  }
  EXPECT_EQ(compared, 20);
  // Frames outside the range are not written.
  EXPECT_FALSE(fs::exists(*dir_ / "part" / FrameName(39)));
}

TEST_F(SynthTest, SourceViewCacheChangesNoPixel) {
  // The full run reused source views (held database frames, fills, run colour matching) ...
  const Json& views = (*full_summary_)["source_views"];
  EXPECT_GT(views["loaded"].get<int64_t>(), 0);
  EXPECT_GT(views["reused"].get<int64_t>(), 0) << views.dump();
  EXPECT_GT(views["cached_mb"].get<double>(), 0);
  // ... and a run without the cache makes the same pixels, loading every view it uses.
  SynthCommandOptions o = SynthCommand("uncached", "40:60", 2);
  o.synth.sources.cache_mb = 0;
  const Json uncached = RunSynth(o);
  EXPECT_EQ(uncached["source_views"]["cached_mb"].get<double>(), 0);
  for (int t = 40; t < 60; ++t) {
    EXPECT_EQ(cv::norm(ReadRgba(*dir_ / "full" / FrameName(t)), ReadRgba(*dir_ / "uncached" / FrameName(t)), cv::NORM_INF), 0)
        << "frame " << t;
  }
  o.synth.sources.cache_mb = -1;
  EXPECT_THROW(RunSynth(o), InputError);
}

TEST_F(SynthTest, ModesCoverTheQuerySilhouetteAndResembleTheTruth) {
  const std::string frames = "0:60:6";
  const Json static_summary = RunSynth(SynthCommand("static", frames, 2, SynthMode::kStatic));
  const Json best_summary = RunSynth(SynthCommand("best", frames, 2, SynthMode::kBestFrame));

  // Which sources filled the actor.
  const Json& full_filled = (*full_summary_)["holes"]["filled_by_source"];
  ASSERT_TRUE(full_filled.contains("head")) << full_filled.dump();
  EXPECT_GT(full_filled["head"].get<int64_t>(), 0);
  EXPECT_GT(full_filled["body:match"].get<int64_t>(), 0);
  EXPECT_FALSE(best_summary["holes"]["filled_by_source"].contains("head"));
  EXPECT_GT(best_summary["holes"]["filled_by_source"]["body:match"].get<int64_t>(), 0);
  EXPECT_TRUE(static_summary["holes"]["filled_by_source"].empty());
  EXPECT_GT(static_summary["holes"]["static_pixels"].get<int64_t>(),
            0.9 * static_summary["holes"]["silhouette_pixels"].get<int64_t>());
  // The colour fits of the filling cameras and the head: none in static mode; where fitted, the
  // transform does not make the overlap worse (it is its least-squares fit, robustly reweighted).
  const Json& fits = (*full_summary_)["color_fits"];
  ASSERT_GT(fits["fitted"].get<int64_t>(), 0) << fits.dump();
  EXPECT_GE(fits["median_overlap_pixels"].get<double>(), 100);
  EXPECT_LE(fits["median_rms_after"].get<double>(), fits["median_rms_before"].get<double>()) << fits.dump();
  EXPECT_EQ(static_summary["color_fits"]["fitted"], 0);
  EXPECT_EQ(static_summary["color_fits"]["not_fitted"], 0);
  EXPECT_TRUE(static_summary["color_fits"]["median_rms_before"].is_null());
  for (const Json* s : {static_cast<const Json*>(full_summary_), &static_summary, &best_summary}) {
    EXPECT_EQ((*s)["empty_frames"], 0);
    // Almost nothing of the silhouette is left unfilled.
    EXPECT_LT((*s)["holes"]["unfilled_pixels"].get<int64_t>(), 0.01 * (*s)["holes"]["silhouette_pixels"].get<int64_t>())
        << (*s)["mode"];
  }

  const Query query = ReadQuery(*dir_ / "query.json");
  const QueryEvaluation eval = EvaluateQuery(query, *actor_, dir_->parent_path());
  std::map<std::string, double> psnr_sum;
  int static_black_where_truth_is_not = 0;
  int frames_checked = 0;
  double static_full_diff = 0;
  for (int t = 0; t < kQueryFrames; t += 6) {
    // The query mesh's silhouette, eroded and dilated.
    const RasterBuffers b = RenderPose(*actor_, eval.frames[t].pose, eval.frames[t].camera, 2);
    cv::Mat silhouette = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (b.labels[b.Index(x, y)] != kNoBodyPart && b.coverage[b.Index(x, y)] >= 128) silhouette.at<uint8_t>(y, x) = 255;
      }
    }
    cv::Mat inner, outer;
    cv::erode(silhouette, inner, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(11, 11)));
    cv::dilate(silhouette, outer, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(17, 17)));
    ASSERT_GT(cv::countNonZero(inner), 200) << "frame " << t;

    const cv::Mat truth_rgba = ReadRgba(*dir_ / "gt" / FrameName(t));
    cv::Mat truth;
    cv::cvtColor(truth_rgba, truth, cv::COLOR_BGRA2BGR);
    const cv::Mat truth_mask = cv::imread((*dir_ / "gt" / "masks" / FrameName(t)).string(), cv::IMREAD_GRAYSCALE);
    std::map<std::string, cv::Mat> bgr_of;
    for (const std::string mode : {"full", "static", "best"}) {
      const cv::Mat rgba = ReadRgba(*dir_ / mode / FrameName(t));
      std::vector<cv::Mat> ch;
      cv::split(rgba, ch);
      const cv::Mat& alpha = ch[3];
      // Opaque inside (a pixel of a mesh crack keeps its partial coverage), transparent far outside.
      EXPECT_EQ(cv::countNonZero((alpha < 128) & inner), 0) << mode << " frame " << t;
      EXPECT_LE(cv::countNonZero((alpha != 255) & inner), 0.01 * cv::countNonZero(inner)) << mode << " frame " << t;
      EXPECT_EQ(cv::countNonZero((alpha != 0) & ~outer), 0) << mode << " frame " << t;
      cv::Mat bgr;
      cv::cvtColor(rgba, bgr, cv::COLOR_BGRA2BGR);
      // No black blots in F_static: facets too small to own a pixel in any camera (fingertips)
      // are sampled, not inpainted from the black outside the silhouette (before: 36 pixels).
      if (mode == "static") static_black_where_truth_is_not += BlackWhereTruthIsNot(bgr, alpha, truth);
      const double psnr = RegionPsnr(bgr, alpha > 127, truth, truth_mask);
      EXPECT_TRUE(std::isfinite(psnr)) << mode << " frame " << t;
      EXPECT_GT(psnr, 12) << mode << " frame " << t;
      psnr_sum[mode] += psnr;
      bgr_of[mode] = bgr;
    }
    static_full_diff += cv::norm(bgr_of["static"], bgr_of["full"], cv::NORM_L1, inner) / cv::countNonZero(inner);
    ++frames_checked;
  }
  ASSERT_EQ(frames_checked, 10);
  EXPECT_EQ(static_black_where_truth_is_not, 0);
  // The warps use the matched frames, F_static one posed frame: they must differ inside the actor
  // (mean absolute difference over 3 channels, 8-bit units per pixel).
  EXPECT_GT(static_full_diff / frames_checked, 3.0);
  std::cout << "mean PSNR inside the actor: full " << psnr_sum["full"] / frames_checked << " dB, best-frame "
            << psnr_sum["best"] / frames_checked << " dB, static " << psnr_sum["static"] / frames_checked
            << " dB; mean |static - full| " << static_full_diff / frames_checked << "\n";
}

TEST_F(SynthTest, RelightingBringsTheModesCloserToTheTruth) {
  // The fixture's full run fitted the studio lighting and cached it beside the plan; the database
  // is only read (it wrote DB/lighting.json into whatever database a plan named, issue 26).
  const Json& lighting = (*full_summary_)["lighting"];
  ASSERT_TRUE(lighting["relight"].get<bool>()) << lighting.dump();
  EXPECT_EQ(lighting["source"], "fitted");
  EXPECT_EQ(lighting["file"], (*dir_ / "lighting.json").string());
  ASSERT_TRUE(fs::exists(*dir_ / "lighting.json"));
  EXPECT_FALSE(fs::exists(*dir_ / "db" / "lighting.json"));
  // The lighting explains a good part of how the colours vary, and the key light's self-shadows
  // take light away (a negative coefficient in every channel).
  EXPECT_LT(lighting["median_relative_residual_fitted"].get<double>(),
            0.9 * lighting["median_relative_residual_flat"].get<double>());
  for (int c = 0; c < 3; ++c) EXPECT_LT(lighting["model"]["shadow_rgb"][c].get<double>(), 0) << lighting.dump();

  // Each mode with and without relighting, against the truth: F_static's single posed frame and
  // best-frame's per-frame sources are lit as the database's poses were, not as the query's.
  const std::string frames = "0:60:6";
  std::map<std::string, double> psnr;
  for (const SynthMode mode : {SynthMode::kStatic, SynthMode::kBestFrame}) {
    for (const bool relight : {true, false}) {
      const std::string name = ToString(mode) + (relight ? "_relit" : "_plain");
      SynthCommandOptions o = SynthCommand(name, frames, 2, mode);
      o.synth.relight.enabled = relight;
      const Json summary = RunSynth(o);
      EXPECT_EQ(summary["lighting"]["relight"].get<bool>(), relight);
      if (relight) EXPECT_EQ(summary["lighting"]["source"], "cache");
      for (int t = 0; t < kQueryFrames; t += 6) {
        const cv::Mat rgba = ReadRgba(*dir_ / name / FrameName(t));
        cv::Mat bgr, truth;
        cv::cvtColor(rgba, bgr, cv::COLOR_BGRA2BGR);
        std::vector<cv::Mat> ch;
        cv::split(rgba, ch);
        cv::cvtColor(ReadRgba(*dir_ / "gt" / FrameName(t)), truth, cv::COLOR_BGRA2BGR);
        const cv::Mat truth_mask = cv::imread((*dir_ / "gt" / "masks" / FrameName(t)).string(), cv::IMREAD_GRAYSCALE);
        psnr[name] += RegionPsnr(bgr, ch[3] > 127, truth, truth_mask) / 10;
      }
    }
  }
  std::cout << "mean PSNR, relit / plain: static " << psnr["static_relit"] << " / " << psnr["static_plain"]
            << " dB, best-frame " << psnr["best-frame_relit"] << " / " << psnr["best-frame_plain"] << " dB\n";
  EXPECT_GT(psnr["static_relit"], psnr["static_plain"] + 0.5);
  EXPECT_GT(psnr["best-frame_relit"], psnr["best-frame_plain"] + 0.2);
}

TEST_F(SynthTest, CorruptLightingCacheIsFittedAgain) {
  // A damaged DB/lighting.json (an interrupted copy, a hand edit) is a warning, not a failure:
  // the lighting is fitted again and, with --cache-lighting, the file rewritten.
  const fs::path db = *dir_ / "db_lighting";
  fs::remove_all(db);
  CopyFolder(*dir_ / "db", db);
  {
    std::ofstream f(db / "lighting.json");
    f << "{\"key\": [1, 2";
  }
  SynthCommandOptions o = SynthCommand("lighting_refit", "0:2", 1, SynthMode::kBestFrame);
  o.database = db;
  o.cache_lighting = true;
  const Json summary = RunSynth(o);
  EXPECT_EQ(summary["lighting"]["source"], "fitted");
  EXPECT_TRUE(summary["lighting"]["relight"].get<bool>());
  EXPECT_EQ(summary["lighting"]["file"], (db / "lighting.json").string());
  const Json cached = ReadJsonFile(db / "lighting.json");
  EXPECT_TRUE(cached["valid"].get<bool>());
  // The same model as the one cached beside the plan (the fit is deterministic).
  EXPECT_EQ(cached["model"], ReadJsonFile(*dir_ / "lighting.json")["model"]);
  // A database's cache is read by every later run, which writes nothing.
  o = SynthCommand("lighting_from_db", "0:2", 1, SynthMode::kBestFrame);
  o.database = db;
  EXPECT_EQ(RunSynth(o)["lighting"]["source"], "cache");
}

// Without --cache-lighting, synthesis leaves the database as it was: no file added or changed.
TEST_F(SynthTest, SynthWritesNothingIntoTheDatabase) {
  const fs::path db = *dir_ / "db_untouched";
  fs::remove_all(db);
  CopyFolder(*dir_ / "db", db);
  const fs::path plan_dir = *dir_ / "plan_elsewhere";
  fs::remove_all(plan_dir);
  fs::create_directories(plan_dir);
  fs::copy_file(*dir_ / "plan.json", plan_dir / "plan.json");
  auto listing = [&] {
    std::map<std::string, std::pair<uintmax_t, fs::file_time_type>> files;
    for (const auto& e : fs::recursive_directory_iterator(db))
      if (e.is_regular_file()) files[e.path().string()] = {e.file_size(), e.last_write_time()};
    return files;
  };
  const auto before = listing();
  SynthCommandOptions o = SynthCommand("db_untouched_out", "0:2", 1, SynthMode::kBestFrame);
  o.plan = plan_dir / "plan.json";
  o.database = db;
  const Json summary = RunSynth(o);
  EXPECT_EQ(summary["lighting"]["source"], "fitted");  // the cache beside the other plan names another database
  EXPECT_TRUE(listing() == before) << "synthesis changed the database";
  EXPECT_TRUE(fs::exists(plan_dir / "lighting.json"));
  o.overwrite = true;
  EXPECT_EQ(RunSynth(o)["lighting"]["source"], "cache");
  EXPECT_TRUE(listing() == before) << "synthesis changed the database";
}

TEST_F(SynthTest, ActorWithoutRestNormalsIsRelitFromThePosedMesh) {
  // Relighting needs normals; an actor without rest normals gets the posed mesh's own, and the
  // frame matches the one made with the actor's normals closely (they are the same normals up to
  // how seams are averaged).
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  Actor bare = *actor_;
  bare.mesh.normals.clear();
  SynthOptions o;
  o.mode = SynthMode::kBestFrame;
  const Synthesizer with(o, db, *actor_, Plan(), eval, *dir_ / "query.json");
  const Synthesizer without(o, db, bare, Plan(), eval, *dir_ / "query.json");
  ASSERT_TRUE(without.lighting().valid());
  const FrameSynthResult a = with.SynthesizeFrame(10, cv::Mat()), b = without.SynthesizeFrame(10, cv::Mat());
  const cv::Mat actor = a.alpha > 0;
  ASSERT_GT(cv::countNonZero(actor), 500);
  EXPECT_LT(cv::norm(a.bgr, b.bgr, cv::NORM_L1, actor) / (3.0 * cv::countNonZero(actor)), 2.0);
}

TEST_F(SynthTest, DeghostingRemovesAPlantedGhost) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  // The frame-view with the longest edge of an arm in front of the torso.
  struct Best { int sequence = -1, frame = -1, camera = -1, edge = 0; } best;
  for (const SequenceInfo& seq : db.Sequences()) {
    for (int f = 0; f < seq.num_frames; ++f) {
      const Pose pose = db.LoadFramePose(seq.id, f, PoseKind::kTracked)->pose;
      for (int c = 0; c < db.NumCameras(); ++c) {
        const int edge = cv::countNonZero(ArmOverTorsoEdge(RenderPose(*actor_, pose, cameras[c], 1), 0.08));
        if (edge > best.edge) best = {seq.id, f, c, edge};
      }
    }
  }
  ASSERT_GE(best.edge, 20) << "no arm in front of the torso in the capture";
  std::string sequence_name;
  for (const SequenceInfo& s : db.Sequences()) {
    if (s.id == best.sequence) sequence_name = s.name;
  }
  const Pose source_pose = db.LoadFramePose(best.sequence, best.frame, PoseKind::kTracked)->pose;

  // Plant the ghost in a copy of the database: the arm and a 3 px band of torso beside its
  // occluding edge become pure green, as if the real arm were wider than the tracked one.
  const fs::path ghost_db = *dir_ / "db_ghost";
  CopyFolder(*dir_ / "db", ghost_db);
  const fs::path image_file = ghost_db / "images" / sequence_name / cameras[best.camera].name /
                              fmt::format("{:06d}.png", best.frame);
  ASSERT_TRUE(fs::exists(image_file)) << image_file;
  {
    const RasterBuffers b = RenderPose(*actor_, source_pose, cameras[best.camera], 1);
    const cv::Mat labels = LabelImage(b);
    cv::Mat band;
    cv::dilate(ArmOverTorsoEdge(b, 0.08), band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    cv::Mat image = cv::imread(image_file.string(), cv::IMREAD_COLOR);
    const cv::Mat mask = db.ReadMask(best.sequence, best.frame, best.camera);
    int planted = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const uint8_t l = labels.at<uint8_t>(y, x);
        if (mask.at<uint8_t>(y, x) && (IsArm(l) || (IsTorso(l) && band.at<uint8_t>(y, x)))) {
          image.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 255, 0);
          planted += IsTorso(l);
        }
      }
    }
    ASSERT_GT(planted, 40);
    ASSERT_TRUE(cv::imwrite(image_file.string(), image));
  }

  // Target: the same pose from a camera turned 6 degrees about the actor, so the torso beside the
  // arm's edge is in view; the plan's one frame names the planted view and the other cameras.
  const QueryEvaluation query = TurnedQuery(source_pose, cameras[best.camera]);
  const Vec3d eye = cameras[best.camera].CenterInWorld();
  auto ref = [&](int camera) {
    return Json{{"db_sequence", sequence_name}, {"db_sequence_id", best.sequence}, {"frame", best.frame},
                {"camera", cameras[camera].name}, {"camera_index", camera}};
  };
  Json others = Json::array();
  std::vector<int> order;
  for (int c = 0; c < db.NumCameras(); ++c) {
    if (c != best.camera) order.push_back(c);
  }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return (cameras[a].CenterInWorld() - eye).norm() < (cameras[b].CenterInWorld() - eye).norm();
  });
  for (int c : order) others.push_back(ref(c));
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", ref(best.camera)},
                                                  {"other_cameras", others}}})}};

  const cv::Mat target_torso = TorsoMask(RenderPose(*actor_, source_pose, query.frames[0].camera, 1));
  const Database ghost = Database::Open(ghost_db, true);
  auto green_on_torso = [&](const Database& database, int deghost_px, int* ghost_pixels) {
    SynthOptions o;
    o.sources.deghost_px = deghost_px;
    o.shadows.lights = 0;
    const Synthesizer synth(o, database, *actor_, plan, query, "deghost_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    if (ghost_pixels) *ghost_pixels = r.stats.ghost_pixels;
    return CountGreen(r.bgr, target_torso);
  };
  int ghosts_off = 0, ghosts_on = 0;
  const int clean = green_on_torso(db, 0, nullptr);
  const int without = green_on_torso(ghost, 0, &ghosts_off);
  // deghost_px is in pixels of a 1296-wide image: 20 is 5 px in these 320-wide sources, wider than
  // the planted 3 px band.
  const int with = green_on_torso(ghost, 20, &ghosts_on);
  std::cout << "green pixels on the target torso: clean " << clean << ", planted ghost " << without
            << ", deghosted " << with << " (" << ghosts_on << " source pixels ignored)\n";
  EXPECT_EQ(clean, 0);
  EXPECT_EQ(ghosts_off, 0);
  EXPECT_GT(ghosts_on, 0);
  EXPECT_GT(without, 30) << "the planted ghost does not reach the target torso: the test has no teeth";
  EXPECT_LT(with, 0.2 * without);
}

// F_static weighs its cameras by the deghosting rule too: a facet's pixel centres near a view's
// occlusion edges count a quarter, and a point is taken from a view's band only where no camera
// sees it outside its band. A 3 px band of torso beside the arm's occluding edge is painted green
// in the view of the first database frame (F_static's frame) that shows the longest such edge, as
// if the real arm were wider than the tracked one; seen from a camera turned 6 degrees from it,
// less of the green reaches the static result's torso with deghosting on (the points no other
// camera sees inside its mask keep the painted view; before, deghost_px did not touch F_static).
TEST_F(SynthTest, StaticTextureAvoidsAPlantedGhost) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo first = db.Sequences().front();
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  int best_camera = -1, best_edge = 0;
  for (int c = 0; c < db.NumCameras(); ++c) {
    const int edge = cv::countNonZero(ArmOverTorsoEdge(RenderPose(*actor_, pose, cameras[c], 1), 0.08));
    if (edge > best_edge) best_edge = edge, best_camera = c;
  }
  ASSERT_GE(best_edge, 10) << "no arm in front of the torso in the first database frame";
  const fs::path ghost_db = *dir_ / "db_static_ghost";
  CopyFolder(*dir_ / "db", ghost_db);
  {
    const RasterBuffers b = RenderPose(*actor_, pose, cameras[best_camera], 1);
    cv::Mat band;
    cv::dilate(ArmOverTorsoEdge(b, 0.08), band, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    const cv::Mat labels = LabelImage(b);
    const fs::path file = ghost_db / "images" / first.name / cameras[best_camera].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (IsTorso(labels.at<uint8_t>(y, x)) && band.at<uint8_t>(y, x)) image.at<cv::Vec3b>(y, x) = cv::Vec3b(0, 255, 0);
      }
    }
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }

  const QueryEvaluation query = TurnedQuery(pose, cameras[best_camera]);
  const cv::Mat target_torso = TorsoMask(RenderPose(*actor_, pose, query.frames[0].camera, 1));
  // Static mode uses none of the plan's frames: any frame of this database's plan will do.
  Json plan = Plan();
  plan["frames"] = Json::array({plan["frames"][0]});
  plan["frames"][0]["target"] = 0;
  const Database ghost = Database::Open(ghost_db, true);
  auto green_on_torso = [&](int deghost_px) {
    SynthOptions o;
    o.mode = SynthMode::kStatic;
    o.sources.deghost_px = deghost_px;
    o.shadows.lights = 0;
    const Synthesizer synth(o, ghost, *actor_, plan, query, "static_ghost_query");
    return CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, target_torso);
  };
  // deghost_px 20 is 5 px in these 320-wide sources, wider than the planted band. F_static takes
  // a band pixel only where no camera sees the point outside its band; most of the planted band
  // is torso that only the ghosted camera sees inside its mask, so the ghost shrinks but stays
  // (before F_static kept to the masks, other cameras' rims and hidden points stood in for it:
  // 111 -> 73 pixels).
  const int without = green_on_torso(0), with = green_on_torso(20);
  std::cout << "green pixels on the static result's torso: deghosting off " << without << ", on " << with << "\n";
  EXPECT_GT(without, 20) << "the planted ghost does not reach the target torso: the test has no teeth";
  EXPECT_LT(with, 0.95 * without);
}

// F_static's cameras vote: a camera whose image of the first database frame is wrong on the
// whole actor (painted green, as if its tracking error put every point on other texture) is
// outvoted wherever two other cameras see the point cleanly; taking the best-ranked camera alone
// copies it wherever that camera is the best. The fixture's 5 cameras are too far apart for three
// to see most points cleanly, so this films one frame with a ring of 10 at twice the size.
TEST_F(SynthTest, StaticTextureOutvotesACameraThatDisagrees) {
  const fs::path db_dir = *dir_ / "db_ring10";
  {
    std::vector<Camera> ring;
    for (int c = 0; c < 10; ++c) {
      const double a = 2 * M_PI * c / 10;
      ring.push_back(LookAtCamera(fmt::format("cam{:02d}", c), Vec3d(3.2 * std::sin(a), 1.4, 3.2 * std::cos(a)),
                                  Vec3d(0, 0.9, 0), Vec3d::UnitY(), 45, 2 * kWidth, 2 * kHeight));
    }
    WriteCamerasJson(*dir_ / "ring10.json", ring);
    CaptureOptions capture;
    capture.rig = (*dir_ / "ring10.json").string();
    capture.motions = {"builtin:walk"};
    capture.frames = "1";
    capture.fps = 30;
    capture.quiet = true;
    fs::remove_all(db_dir);
    CaptureDatabase(capture, *actor_, db_dir);
  }
  const Database db = Database::Open(db_dir, true);
  const SequenceInfo first = db.Sequences().front();
  const std::vector<Camera> cameras = db.Cameras();
  const int painted = 0;
  {
    const fs::path file = db_dir / "images" / first.name / cameras[painted].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), db.ReadMask(first.id, 0, painted) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  const QueryEvaluation query = TurnedQuery(pose, cameras[painted]);
  const RasterBuffers b = RenderPose(*actor_, pose, query.frames[0].camera, 1);
  cv::Mat actor = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int i = 0; i < kWidth * kHeight; ++i) actor.data[i] = b.face_id[i] >= 0 ? 255 : 0;
  const Json match = {{"db_sequence", first.name}, {"db_sequence_id", first.id}, {"frame", 0},
                      {"camera", cameras[painted].name}, {"camera_index", painted}};
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", match},
                                                  {"other_cameras", Json::array()}}})}};
  auto green_on_actor = [&](int vote) {
    SynthOptions o;
    o.mode = SynthMode::kStatic;
    o.shadows.lights = 0;
    o.f_static.vote = vote;
    const Synthesizer synth(o, db, *actor_, plan, query, "static_vote_query");
    return CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, actor);
  };
  const int actor_pixels = cv::countNonZero(actor), alone = green_on_actor(1), voted = green_on_actor(3);
  std::cout << "green pixels on the static result's actor (" << actor_pixels << "): the best camera alone " << alone
            << ", three cameras voting " << voted << "\n";
  EXPECT_GT(alone, actor_pixels / 4) << "the painted camera is rarely the best: the test has no teeth";
  EXPECT_LT(voted, alone / 2);
}

// F_static samples a camera only inside its (eroded) mask: the studio's backdrop, painted green
// outside the first frame's masks in every camera, must not show on the static result's actor.
TEST_F(SynthTest, StaticTextureKeepsToTheSourceMasks) {
  const Database db = Database::Open(*dir_ / "db", true);
  const SequenceInfo first = db.Sequences().front();
  const fs::path green_db = *dir_ / "db_static_backdrop";
  CopyFolder(*dir_ / "db", green_db);
  const std::vector<Camera> cameras = db.Cameras();
  for (int c = 0; c < db.NumCameras(); ++c) {
    const fs::path file = green_db / "images" / first.name / cameras[c].name / "000000.png";
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    const cv::Mat mask = db.ReadMask(first.id, 0, c);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), mask == 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const Pose pose = db.LoadFramePose(first.id, 0, PoseKind::kTracked)->pose;
  const QueryEvaluation query = TurnedQuery(pose, cameras[0]);
  const RasterBuffers b = RenderPose(*actor_, pose, query.frames[0].camera, 1);
  cv::Mat actor = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int i = 0; i < kWidth * kHeight; ++i) actor.data[i] = b.face_id[i] >= 0 ? 255 : 0;
  Json plan = Plan();
  plan["frames"] = Json::array({plan["frames"][0]});
  plan["frames"][0]["target"] = 0;
  SynthOptions o;
  o.mode = SynthMode::kStatic;
  o.shadows.lights = 0;
  const Database green_backdrop = Database::Open(green_db, true);
  const Synthesizer synth(o, green_backdrop, *actor_, plan, query, "static_backdrop_query");
  const int green = CountGreen(synth.SynthesizeFrame(0, cv::Mat()).bgr, actor);
  std::cout << "green pixels on the static result's actor: " << green << " of " << cv::countNonZero(actor) << "\n";
  EXPECT_EQ(green, 0);
}

// Full mode combines the match's warp with its alternates' (other database frames). With the
// match's image painted green on the actor, one alternate only averages the green in (a mean of
// two: 1,131 of the 2,121 actor pixels stay green, 2,116 without alternates); with two, the
// colour farthest from the three's medoid weighs next to nothing where both alternates have the
// pixel (517 stay green: where only one has it). The alternates reach 1,005 of the actor's pixels
// (47%; 2,147 pixels and over half before the retargeter stopped raising the shoulders).
TEST_F(SynthTest, AlternatesOutvoteAMatchThatDisagrees) {
  const fs::path painted_db = *dir_ / "db_painted_match";
  CopyFolder(*dir_ / "db", painted_db);
  const Json plan = FramePlan(0);
  const Json& match = plan["frames"][0]["match"];
  ASSERT_EQ(plan["frames"][0]["alternates"].size(), 2u);
  const Database db = Database::Open(painted_db, true);
  {
    const fs::path file = ImageFile(painted_db, match);
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(0, 255, 0), db.ReadMask(match["db_sequence_id"], match["frame"], match["camera_index"]) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const QueryEvaluation eval = FrameQuery(0);
  auto synthesize = [&](int alternates) {
    SynthOptions o;
    o.shadows.lights = 0;
    o.head.enabled = false;
    o.body.alternates = alternates;
    const Synthesizer synth(o, db, *actor_, plan, eval, "first_frame_query");
    return synth.SynthesizeFrame(0, cv::Mat());
  };
  const FrameSynthResult alone = synthesize(0), one = synthesize(1), two = synthesize(2);
  const cv::Mat actor = alone.alpha == 255;
  const int green_alone = CountGreen(alone.bgr, actor), green_one = CountGreen(one.bgr, actor),
            green_two = CountGreen(two.bgr, actor);
  std::cout << "green pixels on the actor (" << cv::countNonZero(actor) << "): the match alone " << green_alone
            << ", with one alternate " << green_one << ", with two " << green_two << "\n";
  EXPECT_GT(green_alone, cv::countNonZero(actor) / 2) << "the painted match must fill most of the actor";
  EXPECT_EQ(alone.stats.alternate_pixels, 0);
  EXPECT_GT(two.stats.alternate_pixels, 2 * cv::countNonZero(actor) / 5);
  EXPECT_LT(green_two, green_alone / 3);
  EXPECT_LT(green_two, green_one / 2);
}

// Transition blending mixes the partner into the frame by its weight. The partner's database frame
// is painted one colour in every camera (inside the masks); without relighting its warp is that
// colour, so a blended pixel is (1 - w) x the unblended one + w x the colour (without Poisson
// blending and colour fits, which would carry the change beyond the blended pixels).
TEST_F(SynthTest, TransitionBlendMixesThePartnerByItsWeight) {
  const Json full_plan = Plan();
  int t = -1;
  for (size_t i = 0; i < full_plan["frames"].size() && t < 0; ++i) {
    const Json& tr = full_plan["frames"][i]["transition"];
    if (tr.is_object() && tr["partner_weight"].get<double>() > 0.2 && tr["partner_weight"].get<double>() < 0.8 &&
        tr["partner"]["db_sequence"] != full_plan["frames"][i]["match"]["db_sequence"])
      t = static_cast<int>(i);
  }
  ASSERT_GE(t, 0) << "the fixture's plan has no transition to test";
  const Json plan = FramePlan(t, true);
  const Json partner = plan["frames"][0]["transition"]["partner"];
  const double w = plan["frames"][0]["transition"]["partner_weight"];
  const fs::path painted_db = *dir_ / "db_painted_partner";
  CopyFolder(*dir_ / "db", painted_db);
  const Database db = Database::Open(painted_db, true);
  const cv::Vec3b colour(30, 200, 90);
  for (int c = 0; c < db.NumCameras(); ++c) {
    Json ref = partner;
    ref["camera"] = db.Cameras()[c].name;
    const fs::path file = ImageFile(painted_db, ref);
    cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << file;
    image.setTo(cv::Scalar(colour[0], colour[1], colour[2]), db.ReadMask(partner["db_sequence_id"], partner["frame"], c) != 0);
    ASSERT_TRUE(cv::imwrite(file.string(), image));
  }
  const QueryEvaluation eval = FrameQuery(t);
  auto synthesize = [&](bool blend, bool flow) {
    SynthOptions o;
    o.shadows.lights = 0;
    o.head.enabled = false;
    o.relight.enabled = false;
    o.body.alternates = 0;
    o.body.color_adjust = false;
    o.f_static.poisson = false;  // F_static's pixels then stay as they are
    o.transition.enabled = blend;
    o.transition.flow = flow;
    const Synthesizer synth(o, db, *actor_, plan, eval, "transition_query");
    return synth.SynthesizeFrame(0, cv::Mat());
  };
  const FrameSynthResult plain = synthesize(false, false);
  EXPECT_FALSE(plain.stats.blended);
  const int actor = cv::countNonZero(plain.alpha == 255);
  for (const bool flow : {false, true}) {
    SCOPED_TRACE(flow ? "aligned by flow" : "unaligned");
    const FrameSynthResult blended = synthesize(true, flow);
    EXPECT_TRUE(blended.stats.blended);
    int changed = 0, as_weighted = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        if (plain.alpha.at<uint8_t>(y, x) != 255) continue;
        const cv::Vec3b a = plain.bgr.at<cv::Vec3b>(y, x), b = blended.bgr.at<cv::Vec3b>(y, x);
        if (a == b) continue;
        ++changed;
        bool close = true;
        for (int k = 0; k < 3; ++k) close &= std::abs(b[k] - ((1 - w) * a[k] + w * colour[k])) <= 1.01;
        as_weighted += close;
      }
    }
    std::cout << "partner weight " << w << ": " << changed << " of " << actor << " actor pixels blended, "
              << as_weighted << " as (1 - w) x frame + w x partner\n";
    EXPECT_GT(changed, actor / 2);
    // Aligned, the flow's bilinear resampling mixes the black outside the partner's pixels into its
    // border pixels (1,595 of 1,780 follow the formula); unaligned all but a few do (1,920 of 1,925).
    EXPECT_GE(as_weighted, (flow ? 0.85 : 0.99) * changed);
  }
}

// The surface check: a source that sees the actor from behind cannot give the target's front.
// Without the check MLS extrapolates the few constraints both views share (the flanks) over the
// whole torso and copies the back onto the front; with it only surface the source sees is used.
TEST_F(SynthTest, SurfaceCheckKeepsTheBackOffTheFront) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo seq = db.Sequences().front();
  const int camera = 0;
  const Pose pose = db.LoadFramePose(seq.id, 0, PoseKind::kTracked)->pose;
  const Vec3d centre(0, 0.9, 0);
  const Vec3d eye = cameras[camera].CenterInWorld();
  const Vec3d opposite = centre + Eigen::AngleAxisd(M_PI, Vec3d::UnitY()) * (eye - centre);
  QueryEvaluation query;
  QueryFrame qf;
  qf.pose = pose;
  qf.camera = LookAtCamera("target", opposite, centre, Vec3d::UnitY(), 45, kWidth, kHeight);
  query.frames = {qf};
  const Json match = {{"db_sequence", seq.name}, {"db_sequence_id", seq.id}, {"frame", 0},
                      {"camera", cameras[camera].name}, {"camera_index", camera}};
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", match},
                                                  {"other_cameras", Json::array()}}})}};
  // Target torso pixels (query mesh labels), and how many of them each run takes from the match.
  const RasterBuffers target = RenderPose(*actor_, qf.pose, qf.camera, 1);
  cv::Mat torso = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) torso.at<uint8_t>(y, x) = IsTorso(target.labels[target.Index(x, y)]) ? 255 : 0;
  }
  const int torso_pixels = cv::countNonZero(torso);
  ASSERT_GT(torso_pixels, 500);
  // Pixels each run takes from the match: on the torso, and in all.
  struct Taken { int torso = 0, all = 0, rejected = 0; };
  auto from_match = [&](int surface_px) {
    SynthOptions o;
    o.warp.surface_px = surface_px;
    o.shadows.lights = 0;
    o.debug_layers = true;
    const Synthesizer synth(o, db, *actor_, plan, query, "surface_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    cv::Mat match_pixels;
    cv::inRange(r.debug_sources, cv::Scalar(60, 180, 60), cv::Scalar(60, 180, 60), match_pixels);
    return Taken{cv::countNonZero(match_pixels & torso), cv::countNonZero(match_pixels), r.stats.hidden_pixels};
  };
  const Taken off = from_match(0), on = from_match(10);
  std::cout << "taken from the opposite camera: " << off.all << " pixels (" << off.torso << " of " << torso_pixels
            << " torso pixels) without the surface check, " << on.all << " (" << on.torso << ") with it, "
            << on.rejected << " rejected\n";
  EXPECT_EQ(off.rejected, 0);
  // (23 torso pixels since the retargeter stopped raising the shoulders; 50+ before.)
  EXPECT_GT(off.torso, 15) << "no back copied onto the front torso: the test has no teeth";
  // The torso is 20 cm deep: nothing of its back may stand in for its front. What stays elsewhere
  // is surface both cameras see at grazing angles (flanks of thin limbs).
  EXPECT_EQ(on.torso, 0);
  EXPECT_GT(on.rejected, off.all / 3);
  EXPECT_LT(on.all, 0.6 * off.all);
}

// The head source is used when the target sees the face, not when it sees the back of the head.
TEST_F(SynthTest, HeadSourceOnlyWhereTheFaceIsSeen) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const SequenceInfo seq = db.Sequences().front();
  const Pose pose = db.LoadFramePose(seq.id, 0, PoseKind::kTracked)->pose;
  auto ref = [&](int camera) {
    return Json{{"db_sequence", seq.name}, {"db_sequence_id", seq.id}, {"frame", 0},
                {"camera", cameras[camera].name}, {"camera_index", camera}};
  };
  const Json plan = {{"frames", Json::array({Json{{"target", 0}, {"how", "frame_to_sequence"}, {"match", ref(0)},
                                                  {"head", ref(1)}, {"other_cameras", Json::array()}}})}};
  // The actor faces +Z at rest; the sequence's first frame is close to that.
  auto head_pixels = [&](const Vec3d& eye, double face_share) {
    QueryEvaluation query;
    QueryFrame qf;
    qf.pose = pose;
    qf.camera = LookAtCamera("target", eye, Vec3d(0, 1.5, 0), Vec3d::UnitY(), 30, kWidth, kHeight);
    query.frames = {qf};
    SynthOptions o;
    o.head.face_share = face_share;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, plan, query, "head_query");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    for (const auto& [label, n] : r.stats.filled_by) {
      if (label == "head") return n;
    }
    return 0;
  };
  const Vec3d front(0, 1.6, 3), back(0, 1.6, -3);
  EXPECT_GT(head_pixels(front, 0.2), 50);
  EXPECT_EQ(head_pixels(back, 0.2), 0);
  EXPECT_GT(head_pixels(back, 0), 0) << "the paper's rule (0) takes the head source regardless";
}

// Alpha: the query mesh's coverage inside its silhouette (opaque but for the rim's partly covered
// pixels), the warped source masks only in the band around it that the options give.
TEST_F(SynthTest, AlphaIsTheMeshCoverageInsideAndTheWarpedMasksInTheBand) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
  cv::Mat opaque = cv::Mat::zeros(kHeight, kWidth, CV_8UC1), covered = opaque.clone();
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (b.labels[b.Index(x, y)] == kNoBodyPart) continue;
      covered.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)] > 0 ? 255 : 0;
      opaque.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)] == 255 ? 255 : 0;
    }
  }
  ASSERT_GT(cv::countNonZero(opaque), 500);
  auto alpha_of = [&](int band, int band_inside) {
    SynthOptions o;
    o.alpha.band_px = band;
    o.alpha.band_inside_px = band_inside;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, Plan(), eval, *dir_ / "query.json");
    return synth.SynthesizeFrame(0, cv::Mat()).alpha;
  };
  cv::Mat band3;
  cv::dilate(covered, band3, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
  const cv::Mat by_default = alpha_of(3, 0), coverage_only = alpha_of(0, 0), straddling = alpha_of(3, 3);
  const int frayed = cv::countNonZero((by_default != 255) & opaque);
  EXPECT_LE(frayed, 0.01 * cv::countNonZero(opaque)) << "only holes are not opaque inside";
  EXPECT_EQ(cv::countNonZero((by_default > 0) & ~band3), 0);
  EXPECT_EQ(cv::countNonZero((coverage_only > 0) & ~covered), 0);
  // The paper's band straddling the silhouette lets the warped masks fray its inner rim.
  EXPECT_GT(cv::countNonZero((straddling != 255) & opaque), frayed + 20);
  SynthOptions bad;
  bad.alpha.band_inside_px = -1;
  EXPECT_THROW(bad.Check(), InputError);
}

// The pixels the query mesh covers less than half of lie outside the silhouette, where no warp
// looks with the band off. They take F_static's colour and keep the mesh's coverage as alpha in
// every mode (before, full and best-frame mode dropped them to the background).
TEST_F(SynthTest, PartlyCoveredEdgePixelsKeepTheMeshCoverage) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
  cv::Mat coverage = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (b.labels[b.Index(x, y)] != kNoBodyPart) coverage.at<uint8_t>(y, x) = b.coverage[b.Index(x, y)];
    }
  }
  const cv::Mat faint = (coverage > 0) & (coverage < 128);
  ASSERT_GT(cv::countNonZero(faint), 20);
  for (SynthMode mode : {SynthMode::kFull, SynthMode::kBestFrame, SynthMode::kStatic}) {
    SCOPED_TRACE(ToString(mode));
    SynthOptions o;
    o.mode = mode;
    o.alpha.band_px = 0;
    o.shadows.lights = 0;
    const Synthesizer synth(o, db, *actor_, Plan(), eval, *dir_ / "query.json");
    const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
    EXPECT_EQ(cv::countNonZero((r.alpha != coverage) & faint), 0);
    if (mode != SynthMode::kStatic) EXPECT_GT(r.stats.static_edge_pixels, 0);
  }
}

// The band outside the query mesh's silhouette shows what the mesh lacks, and only that. With
// source masks that are exactly the tracked meshes' silhouettes there is nothing the mesh lacks:
// alpha outside the silhouette is the mesh's own partial coverage, although the warp maps some of
// those pixels onto the source's actor (where the tracked and the query mesh disagree). With a
// 2-pixel fringe of green "hair" planted around every source's head, beyond its mesh, the hair
// shows in the band around the target's head.
TEST_F(SynthTest, AlphaBandShowsWhatTheMeshLacks) {
  const Database db = Database::Open(*dir_ / "db", true);
  const std::vector<Camera> cameras = db.Cameras();
  const fs::path exact_db = *dir_ / "db_exact_masks", hair_db = *dir_ / "db_hair";
  CopyFolder(*dir_ / "db", exact_db);
  CopyFolder(*dir_ / "db", hair_db);
  int hair_pixels = 0;
  for (const SequenceInfo& seq : db.Sequences()) {
    for (int f = 0; f < seq.num_frames; ++f) {
      const Pose pose = db.LoadFramePose(seq.id, f, PoseKind::kTracked)->pose;
      for (int c = 0; c < db.NumCameras(); ++c) {
        const RasterBuffers b = RenderPose(*actor_, pose, cameras[c], 1);
        const cv::Mat labels = LabelImage(b);
        const cv::Mat mesh = labels != kNoBodyPart;
        cv::Mat fringe;
        cv::dilate(labels == static_cast<uint8_t>(BodyPart::kHead), fringe,
                   cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
        fringe &= ~mesh;
        hair_pixels += cv::countNonZero(fringe);
        const fs::path rel = fs::path(seq.name) / cameras[c].name / fmt::format("{:06d}.png", f);
        ASSERT_TRUE(fs::exists(exact_db / "masks" / rel)) << rel;
        ASSERT_TRUE(cv::imwrite((exact_db / "masks" / rel).string(), mesh));
        ASSERT_TRUE(cv::imwrite((hair_db / "masks" / rel).string(), mesh | fringe));
        cv::Mat image = cv::imread((hair_db / "images" / rel).string(), cv::IMREAD_COLOR);
        ASSERT_FALSE(image.empty()) << rel;
        image.setTo(cv::Scalar(0, 255, 0), fringe);
        ASSERT_TRUE(cv::imwrite((hair_db / "images" / rel).string(), image));
      }
    }
  }
  ASSERT_GT(hair_pixels, 1000);

  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Database exact = Database::Open(exact_db, true), hair = Database::Open(hair_db, true);
  SynthOptions o;
  o.shadows.lights = 0;
  int misplaced = 0, covered_outside = 0, hair_shown = 0;
  for (int t : {0, 20, 40}) {
    const RasterBuffers b = RenderPose(*actor_, eval.frames[t].pose, eval.frames[t].camera, 2);
    cv::Mat coverage(kHeight, kWidth, CV_8UC1), outside(kHeight, kWidth, CV_8UC1), head(kHeight, kWidth, CV_8UC1);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const int i = b.Index(x, y);
        const bool labelled = b.labels[i] != kNoBodyPart;
        coverage.at<uint8_t>(y, x) = labelled ? b.coverage[i] : 0;
        outside.at<uint8_t>(y, x) = labelled && b.coverage[i] >= 128 ? 0 : 255;
        head.at<uint8_t>(y, x) = b.labels[i] == static_cast<uint8_t>(BodyPart::kHead) ? 255 : 0;
      }
    }
    cv::Mat near_head;
    cv::dilate(head, near_head, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(7, 7)));
    {
      const Synthesizer synth(o, exact, *actor_, Plan(), eval, *dir_ / "query.json");
      const FrameSynthResult r = synth.SynthesizeFrame(t, cv::Mat());
      misplaced += cv::countNonZero((r.alpha > coverage) & outside);
      covered_outside += cv::countNonZero((coverage > 0) & outside);
    }
    {
      const Synthesizer synth(o, hair, *actor_, Plan(), eval, *dir_ / "query.json");
      const FrameSynthResult r = synth.SynthesizeFrame(t, cv::Mat());
      hair_shown += CountGreen(r.bgr, outside & near_head & (r.alpha > 128));
    }
  }
  std::cout << "alpha above the mesh's coverage outside the silhouette: " << misplaced << " pixels (exact masks; "
            << covered_outside << " partly covered there); planted hair shown in the band: " << hair_shown << "\n";
  EXPECT_GT(covered_outside, 100);
  EXPECT_EQ(misplaced, 0);
  EXPECT_GT(hair_shown, 30);
}

// In the alpha band the alternates vote: "hair" planted beyond the head mesh of the match's view
// alone, as a tracking error spills in one source, shows with the match alone (73 pixels over six
// frames) and is voted down by two alternates whose views lack it (none: the median of three
// masks). Hair that every source shows stays (AlphaBandShowsWhatTheMeshLacks).
TEST_F(SynthTest, AlternatesVoteDownOneSourcesSpillInTheBand) {
  const Json full_plan = Plan();
  const std::vector<int> frames = {0, 10, 20, 30, 40, 50};
  const fs::path spill_db = *dir_ / "db_spill";
  CopyFolder(*dir_ / "db", spill_db);
  const Database db = Database::Open(spill_db, true);
  // The fringe around the head of each tested frame's match view, in that view only.
  for (int t : frames) {
    const Json& match = full_plan["frames"][t]["match"];
    const int seq = match["db_sequence_id"], frame = match["frame"], camera = match["camera_index"];
    const Pose pose = db.LoadFramePose(seq, frame, PoseKind::kTracked)->pose;
    const cv::Mat labels = LabelImage(RenderPose(*actor_, pose, db.Cameras()[camera], 1));
    cv::Mat fringe;
    cv::dilate(labels == static_cast<uint8_t>(BodyPart::kHead), fringe, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
    fringe &= labels == kNoBodyPart;
    const fs::path rel = fs::path(match["db_sequence"].get<std::string>()) / match["camera"].get<std::string>() /
                         fmt::format("{:06d}.png", frame);
    cv::Mat mask = cv::imread((spill_db / "masks" / rel).string(), cv::IMREAD_GRAYSCALE);
    cv::Mat image = cv::imread((spill_db / "images" / rel).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(mask.empty() || image.empty()) << rel;
    mask.setTo(255, fringe);
    image.setTo(cv::Scalar(0, 255, 0), fringe);
    ASSERT_TRUE(cv::imwrite((spill_db / "masks" / rel).string(), mask));
    ASSERT_TRUE(cv::imwrite((spill_db / "images" / rel).string(), image));
  }
  int alone = 0, voted = 0;
  for (int t : frames) {
    const Json plan = FramePlan(t);
    ASSERT_EQ(plan["frames"][0]["alternates"].size(), 2u);
    const QueryEvaluation eval = FrameQuery(t);
    const RasterBuffers b = RenderPose(*actor_, eval.frames[0].pose, eval.frames[0].camera, 2);
    cv::Mat outside(kHeight, kWidth, CV_8UC1);
    for (int i = 0; i < kWidth * kHeight; ++i)
      outside.data[i] = b.labels[i] != kNoBodyPart && b.coverage[i] >= 128 ? 0 : 255;
    auto spill_shown = [&](int alternates) {
      SynthOptions o;
      o.shadows.lights = 0;
      o.head.enabled = false;
      o.body.alternates = alternates;
      const Synthesizer synth(o, db, *actor_, plan, eval, "spill_query");
      const FrameSynthResult r = synth.SynthesizeFrame(0, cv::Mat());
      return CountGreen(r.bgr, outside & (r.alpha > 128));
    };
    alone += spill_shown(0);
    voted += spill_shown(2);
  }
  std::cout << "one source's spill shown in the band: the match alone " << alone << ", with two alternates " << voted << "\n";
  EXPECT_GT(alone, 20);
  EXPECT_LT(voted, alone / 4);
}

// Ground shadows fall away from the main light: the darkened background pixels lie on the side of
// the actor's feet opposite the light, and move over when the light does.
TEST_F(SynthTest, GroundShadowFallsAwayFromTheLight) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Camera& camera = eval.frames[0].camera;
  const Vec3d root = eval.frames[0].pose.root_translation;
  const Vec3d feet(root.x(), 0, root.z());
  const cv::Mat grey(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  // Image direction of the shadow: centroid of darkened pixels off the actor minus the feet.
  auto shadow_offset = [&](const Vec3d& light) -> Vec2d {
    SynthOptions o;
    o.scene.light_dir = light;
    o.shadows.strength = 0.5;
    const Synthesizer synth(o, db, *actor_, Plan(), eval, *dir_ / "query.json");
    const FrameSynthResult r = synth.SynthesizeFrame(0, grey);
    double sx = 0, sy = 0;
    int n = 0;
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        // The actor is opaque; the shadow is in the alpha too, half transparent at this strength.
        if (r.alpha.at<uint8_t>(y, x) > 200 || r.bgr.at<cv::Vec3b>(y, x)[1] > 118) continue;
        sx += x, sy += y, ++n;
      }
    }
    EXPECT_GT(n, 30) << "no shadow";
    Vec2d f;
    EXPECT_TRUE(camera.Project(feet, &f));
    return Vec2d(sx / std::max(1, n), sy / std::max(1, n)) - f;
  };
  // Where the shadow of a light from `light` should go: from the feet along the floor, away.
  auto expected = [&](const Vec3d& light) -> Vec2d {
    Vec2d f, g;
    EXPECT_TRUE(camera.Project(feet, &f));
    EXPECT_TRUE(camera.Project(feet - 0.5 * Vec3d(light.x(), 0, light.z()).normalized(), &g));
    return (g - f).normalized();
  };
  const Vec3d key(0.55, 0.75, 0.60), mirrored(-0.55, 0.75, -0.60);
  const Vec2d a = shadow_offset(key), b = shadow_offset(mirrored);
  std::cout << "shadow offset from the feet: " << a.transpose() << " px (key light), " << b.transpose()
            << " px (mirrored light)\n";
  EXPECT_GT(a.normalized().dot(expected(key)), 0.7);
  EXPECT_GT(b.normalized().dot(expected(mirrored)), 0.7);
}

// One shadow light without spread is a point light: its ground shadow is hard, at the target's
// resolution (no pixel off the actor between lit and fully shadowed). Shadows rendered at half
// resolution and blurred had a penumbra of several pixels whatever the light.
TEST_F(SynthTest, PointLightCastsAHardGroundShadow) {
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const cv::Mat grey(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  SynthOptions o;
  o.shadows.lights = 1;
  o.shadows.spread_deg = 0;
  o.shadows.strength = 0.5;
  const Synthesizer synth(o, db, *actor_, Plan(), eval, *dir_ / "query.json");
  const FrameSynthResult r = synth.SynthesizeFrame(0, grey);
  int lit = 0, shadowed = 0, between = 0;
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      if (r.alpha.at<uint8_t>(y, x) > 0) continue;  // the actor and its alpha band
      const int g = r.bgr.at<cv::Vec3b>(y, x)[1];
      if (g == 128) ++lit;
      else if (g == 64) ++shadowed;
      else ++between;
    }
  }
  std::cout << "off the actor: " << lit << " lit, " << shadowed << " in full shadow, " << between << " between\n";
  EXPECT_GT(shadowed, 100);
  EXPECT_EQ(between, 0);
}

TEST_F(SynthTest, PlanOfAnotherDatabaseIsAnInputError) {
  Json plan = Plan();
  plan["frames"][0]["match"]["db_sequence_id"] = 999;
  SynthCommandOptions o = SynthCommand("other_db", "0:1", 1);
  o.plan = WritePlan(plan, "plan_other_db.json");
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("999"), std::string::npos) << message;
  EXPECT_NE(message.find("another database"), std::string::npos) << message;
}

// A partner_weight of 1e308 changed pixels, and get<int>() wrapped a frame of 2^32 to 0 (issue 26).
TEST_F(SynthTest, PlanNumbersOutsideTheirRangeAreInputErrors) {
  Json plan = Plan();
  plan["frames"][0]["transition"] = {{"index", 0}, {"partner", plan["frames"][0]["match"]}, {"partner_weight", 1e308}};
  SynthCommandOptions o = SynthCommand("bad_weight", "0:1", 1);
  o.plan = WritePlan(plan, "plan_bad_weight.json");
  std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("plan_bad_weight.json: field 'frames[0].transition.partner_weight': 1e+308 is outside the "
                         "allowed range [0, 1]"),
            std::string::npos)
      << message;
  plan = Plan();
  plan["frames"][0]["match"]["frame"] = 4294967296u;
  o = SynthCommand("bad_frame", "0:1", 1);
  o.plan = WritePlan(plan, "plan_bad_frame.json");
  message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("field 'frames[0].match.frame': 4294967296 is outside the allowed range"), std::string::npos)
      << message;
}

TEST_F(SynthTest, PlanWithSwappedCameraNamesIsAnInputError) {
  Json plan = Plan();
  Json& match = plan["frames"][0]["match"];
  const int c = match["camera_index"].get<int>();
  const std::string wrong = fmt::format("cam{:02d}", (c + 1) % 5);
  match["camera"] = wrong;
  SynthCommandOptions o = SynthCommand("swapped", "0:1", 1);
  o.plan = WritePlan(plan, "plan_swapped.json");
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find("'" + wrong + "'"), std::string::npos) << message;
  EXPECT_NE(message.find("frames[0].match"), std::string::npos) << message;
}

TEST_F(SynthTest, MissingSourceImageIsAnInputErrorNamingTheFile) {
  const fs::path db = *dir_ / "db_missing";
  CopyFolder(*dir_ / "db", db);
  const Json plan = Plan();
  const fs::path missing = ImageFile(db, plan["frames"][0]["match"]);
  ASSERT_TRUE(fs::exists(missing)) << missing;
  fs::remove(missing);
  SynthCommandOptions o = SynthCommand("missing", "0:1", 1);
  o.database = db;
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(missing.string()), std::string::npos) << message;
  EXPECT_NE(message.find("missing"), std::string::npos) << message;
}

TEST_F(SynthTest, CameraThatSeesNothingGivesBackgroundOnlyFrames) {
  Query away = ReadQuery(*dir_ / "query.json");
  FixedPathOptions fixed;
  fixed.position_in_world = Vec3d(0, 1.5, 4);
  fixed.target_in_world = Vec3d(0, 1.5, 10);  // looking away from the studio centre
  away.camera_path = CameraPath::Fixed(fixed);
  WriteQuery(*dir_ / "query_away.json", away);
  Json plan = Plan();
  plan["query"] = (*dir_ / "query_away.json").string();
  SynthCommandOptions o = SynthCommand("away", "0:3", 2);
  o.plan = WritePlan(plan, "plan_away.json");
  o.background = "#204060";
  const Json summary = RunSynth(o);
  EXPECT_EQ(summary["empty_frames"], 3);
  EXPECT_EQ(summary["holes"]["silhouette_pixels"], 0);
  for (int t = 0; t < 3; ++t) {
    const cv::Mat rgba = ReadRgba(*dir_ / "away" / FrameName(t));
    ASSERT_EQ(rgba.size(), cv::Size(kWidth, kHeight));
    // Everything is the background colour (BGR 0x60, 0x40, 0x20), alpha 0.
    std::vector<cv::Mat> ch;
    cv::split(rgba, ch);
    EXPECT_EQ(cv::countNonZero(ch[3]), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[0] != 0x60), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[1] != 0x40), 0) << t;
    EXPECT_EQ(cv::countNonZero(ch[2] != 0x20), 0) << t;
  }
}

TEST_F(SynthTest, MissingBackgroundPlateIsAnInputErrorBeforeAnyFrame) {
  const fs::path plates = *dir_ / "plates_without_32";
  CopyFolder(*dir_ / "gt" / "backdrop", plates);
  fs::remove(plates / FrameName(32));
  // Frames 0-19 in full mode with a 15-frame window average frames up to 34: plate 32 is needed.
  SynthCommandOptions o = SynthCommand("missing_plate", "0:20", 2);
  o.synth.temporal_filter.radius = 15;
  o.background = plates.string();
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(plates.string()), std::string::npos) << message;
  EXPECT_NE(message.find(FrameName(32)), std::string::npos) << message;
  EXPECT_NE(message.find("1 background plate(s) missing"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(o.output / FrameName(0)));
  // Frames 0-9 reach frame 30 at most (frame 0's window, shifted at the video's start, is 0-30):
  // they do not need it.
  o = SynthCommand("missing_plate", "0:10", 2);
  o.synth.temporal_filter.radius = 15;
  o.background = plates.string();
  EXPECT_EQ(RunSynth(o)["frames"], 10);
}

TEST_F(SynthTest, BackgroundOfTheWrongSizeIsAnInputError) {
  const fs::path file = *dir_ / "small_background.png";
  cv::imwrite(file.string(), cv::Mat(kHeight / 2, kWidth / 2, CV_8UC3, cv::Scalar(10, 20, 30)));
  SynthCommandOptions o = SynthCommand("bad_background", "0:1", 1);
  o.background = file.string();
  const std::string message = testing::InputErrorMessage([&] { RunSynth(o); });
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_NE(message.find("160x120"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(o.output / FrameName(0)));

  // The same through the library: a plate of another size for one frame.
  const Database db = Database::Open(*dir_ / "db", true);
  const QueryEvaluation eval = EvaluateQuery(ReadQuery(*dir_ / "query.json"), *actor_);
  const Synthesizer synth(SynthOptions{}, db, *actor_, Plan(), eval, *dir_ / "query.json");
  EXPECT_THROW(synth.SynthesizeFrame(0, cv::Mat(kHeight, kWidth + 2, CV_8UC3)), InputError);
}

}  // namespace
}  // namespace vbc
