// End to end on a small studio capture: the sample actor filmed by 5 cameras at 320x240 (walk,
// wave, punch), a boxing query seen by an orbiting camera, its plan and its ground truth, built once
// for the whole suite. Synthesis is checked for frame independence, deghosting of a planted ghost,
// the three modes against the truth, and clear errors on bad input.
// The tests are in four files by theme: here frame independence, caches, the modes and relighting;
// synth_deghost_test.cc, synth_compositing_test.cc and synth_input_test.cc the rest.
#include "vbc/synthesis/synth_test_util.h"

namespace vbc::synth_test {
namespace {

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
  const Synthesizer with(o, db, *actor_, PlanOf(Plan()), eval, *dir_ / "query.json");
  const Synthesizer without(o, db, bare, PlanOf(Plan()), eval, *dir_ / "query.json");
  ASSERT_TRUE(without.lighting().valid());
  const FrameSynthResult a = with.SynthesizeFrame(10, cv::Mat()), b = without.SynthesizeFrame(10, cv::Mat());
  const cv::Mat actor = a.alpha > 0;
  ASSERT_GT(cv::countNonZero(actor), 500);
  EXPECT_LT(cv::norm(a.bgr, b.bgr, cv::NORM_L1, actor) / (3.0 * cv::countNonZero(actor)), 2.0);
}

}  // namespace
}  // namespace vbc::synth_test
