#include "vbc/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "vbc/eval/eval_test_util.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/file_read.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"
#include "vbc/util/test_paths.h"

namespace vbc {
namespace {

namespace fs = std::filesystem;
using testing::ActorMask;
using testing::ShiftFrame;
using testing::TempDir;
using testing::TexturedImage;
using testing::WriteRgbaFrames;

const cv::Size kSize(96, 72);
constexpr int kFrames = 5;

EvalOptions QuietOptions() {
  EvalOptions options;
  options.progress.quiet = true;
  return options;
}

// A static scene: the same textured actor in every frame.
std::vector<EvalFrame> StaticTruth() {
  return std::vector<EvalFrame>(kFrames, EvalFrame{TexturedImage(42, kSize), ActorMask(kSize)});
}

// The truth with frame t shifted by shift(t) pixels (image and mask content).
template <typename Shift>
std::vector<EvalFrame> Shifted(const std::vector<EvalFrame>& truth, Shift shift) {
  std::vector<EvalFrame> frames;
  for (int t = 0; t < static_cast<int>(truth.size()); ++t) {
    frames.push_back(ShiftFrame(truth[t], shift(t)));
  }
  return frames;
}

// Folder root/<name> holding `frames`.
fs::path Folder(const fs::path& root, const std::string& name, const std::vector<EvalFrame>& frames) {
  WriteRgbaFrames(root / name, frames);
  return root / name;
}

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& line : SplitString(ReadFileToString(path), '\n')) {
    if (!line.empty()) rows.push_back(SplitString(line, ','));
  }
  return rows;
}

// The CSV field equals the in-memory value (shortest round-trip formatting), NaN = empty.
void ExpectCsvValue(const std::string& field, double value) {
  if (std::isnan(value)) {
    EXPECT_TRUE(field.empty()) << field;
  } else {
    ASSERT_FALSE(field.empty());
    EXPECT_EQ(std::stod(field), value);
  }
}

TEST(EvaluateTest, TruthAgainstItselfIsPerfect) {
  const fs::path root = TempDir("eval_self");
  const fs::path truth = Folder(root, "truth", StaticTruth());
  const EvalOptions options = QuietOptions();
  const EvalSummary summary = Evaluate(options, {{"self", truth}}, truth, root / "out");
  ASSERT_EQ(summary.modes.size(), 1u);
  const ModeSummary& mode = summary.modes[0];
  ASSERT_EQ(mode.frames.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(mode.psnr_capped_frames, kFrames);
  for (int t = 0; t < kFrames; ++t) {
    const FrameMetrics& f = mode.frames[t];
    EXPECT_TRUE(f.psnr_capped);
    EXPECT_EQ(f.psnr, options.metrics.psnr_cap_db);
    EXPECT_NEAR(f.ssim, 1.0, 1e-9);
    if (t + 1 < kFrames) {
      EXPECT_EQ(f.tof, 0.0);
      EXPECT_EQ(f.tde, 0.0);
    } else {
      EXPECT_TRUE(std::isnan(f.tof));
      EXPECT_TRUE(std::isnan(f.tde));
    }
  }
  EXPECT_EQ(mode.tof.count, kFrames - 1);
  EXPECT_EQ(mode.tof.mean, 0.0);
  EXPECT_EQ(mode.tde.max, 0.0);
}

TEST(EvaluateTest, OnePixelShiftLowersPsnrSsimAndTemporalMetricsSeeOnlyAlternatingShift) {
  const fs::path root = TempDir("eval_shift");
  const std::vector<EvalFrame> truth_frames = StaticTruth();
  const fs::path truth = Folder(root, "truth", truth_frames);
  const fs::path constant = Folder(root, "constant", Shifted(truth_frames, [](int) { return 1; }));
  const fs::path alternating =
      Folder(root, "alternating", Shifted(truth_frames, [](int t) { return t % 2; }));
  const EvalSummary summary = Evaluate(
      QuietOptions(), {{"constant", constant}, {"alternating", alternating}}, truth, root / "out");
  ASSERT_EQ(summary.modes.size(), 2u);
  const ModeSummary& c = summary.modes[0];
  const ModeSummary& a = summary.modes[1];
  // Every frame of `constant` is shifted: finite, lower PSNR; SSIM measurably below 1.
  EXPECT_EQ(c.psnr_capped_frames, 0);
  EXPECT_LT(c.psnr.max, 35);
  EXPECT_LT(c.ssim.max, 0.95);
  // The scene is static, so both temporal differences are zero everywhere: R_{t+1} − R_t =
  // shift(G_{t+1} − G_t) = 0 = G_{t+1} − G_t. A constant misalignment does not flicker, and both
  // flows are ≈ 0. (On a moving scene the shifted temporal difference would no longer cancel.)
  EXPECT_EQ(c.tde.max, 0.0);
  EXPECT_LT(c.tof.max, 0.05);
  // `alternating` jumps by one pixel between frames while the truth stands still.
  EXPECT_EQ(a.psnr_capped_frames, (kFrames + 1) / 2);  // Frames 0, 2, 4 are unshifted.
  EXPECT_GT(a.tde.min, 3.0);
  EXPECT_GT(a.tof.min, 0.5);
  EXPECT_LT(a.tof.max, 1.5);
}

TEST(EvaluateTest, TwoModesWriteCsvJsonAndPlotMatchingTheSummary) {
  const fs::path root = TempDir("eval_files");
  const std::vector<EvalFrame> truth_frames = StaticTruth();
  const fs::path truth = Folder(root, "truth", truth_frames);
  const fs::path good = Folder(root, "good", truth_frames);
  const fs::path bad =
      Folder(root, "bad", Shifted(truth_frames, [](int t) { return t % 3 == 1 ? 2 : 1; }));
  const fs::path out = root / "out";
  fs::remove_all(out);
  const EvalOptions options = QuietOptions();
  const EvalSummary summary = RunEvalCommand(
      options, {"full=" + good.string(), "static=" + bad.string()}, truth.string(), out.string());
  ASSERT_EQ(summary.modes.size(), 2u);
  EXPECT_EQ(summary.modes[0].name, "full");
  EXPECT_EQ(summary.modes[1].name, "static");
  EXPECT_GT(summary.modes[0].psnr.mean, summary.modes[1].psnr.mean);
  EXPECT_GT(summary.modes[0].ssim.mean, summary.modes[1].ssim.mean);
  EXPECT_LT(summary.modes[0].tof.mean, summary.modes[1].tof.mean);
  EXPECT_LT(summary.modes[0].tde.mean, summary.modes[1].tde.mean);

  // CSV rows equal the per-frame numbers.
  for (const ModeSummary& mode : summary.modes) {
    const auto rows = ReadCsv(out / ("per_frame_" + mode.name + ".csv"));
    ASSERT_EQ(rows.size(), static_cast<size_t>(kFrames + 1));
    EXPECT_EQ(rows[0], (std::vector<std::string>{"frame", "psnr", "ssim", "tof", "tde", "detail_ratio",
                                                 "flip", "head_psnr", "head_ssim", "head_detail_ratio"}));
    for (int t = 0; t < kFrames; ++t) {
      const auto& row = rows[t + 1];
      ASSERT_GE(row.size(), 3u);
      EXPECT_EQ(row[0], std::to_string(t));
      const FrameMetrics& f = mode.frames[t];
      ExpectCsvValue(row[1], f.psnr);
      ExpectCsvValue(row[2], f.ssim);
      ExpectCsvValue(row.size() > 3 ? row[3] : "", f.tof);
      ExpectCsvValue(row.size() > 4 ? row[4] : "", f.tde);
      ExpectCsvValue(row.size() > 5 ? row[5] : "", f.detail_ratio);
      ExpectCsvValue(row.size() > 6 ? row[6] : "", f.flip);
      // No head_masks/ in this truth: the head columns are empty.
      EXPECT_TRUE(std::isnan(f.head.psnr));
      ExpectCsvValue(row.size() > 7 ? row[7] : "", f.head.psnr);
    }
  }

  // summary.json: frames, modes.<name>.{psnr,ssim,tof,tde} = means, min/max.
  const Json json = ReadJsonFile(out / "summary.json");
  EXPECT_EQ(json.at("frames").get<int>(), kFrames);
  for (const ModeSummary& mode : summary.modes) {
    const Json& m = json.at("modes").at(mode.name);
    EXPECT_EQ(m.at("psnr").get<double>(), mode.psnr.mean);
    EXPECT_EQ(m.at("ssim").get<double>(), mode.ssim.mean);
    EXPECT_EQ(m.at("tof").get<double>(), mode.tof.mean);
    EXPECT_EQ(m.at("tde").get<double>(), mode.tde.mean);
    EXPECT_EQ(m.at("detail_ratio").get<double>(), mode.detail_ratio.mean);
    EXPECT_EQ(m.at("flip").get<double>(), mode.flip.mean);
    EXPECT_TRUE(m.at("head").at("psnr").is_null());
    EXPECT_EQ(m.at("head").at("frames").get<int>(), 0);
    EXPECT_EQ(m.at("min").at("psnr").get<double>(), mode.psnr.min);
    EXPECT_EQ(m.at("max").at("tde").get<double>(), mode.tde.max);
    double psnr_sum = 0;
    for (const FrameMetrics& f : mode.frames) psnr_sum += f.psnr;
    EXPECT_NEAR(mode.psnr.mean, psnr_sum / kFrames, 1e-12);
    double tde_sum = 0;
    for (int t = 0; t + 1 < kFrames; ++t) tde_sum += mode.frames[t].tde;
    EXPECT_NEAR(mode.tde.mean, tde_sum / (kFrames - 1), 1e-12);
    // tde_zones: the four zones' parts add up to tDE, their shares to 1.
    double part_sum = 0, share_sum = 0;
    for (const char* zone : {"interior", "rim", "swept", "background"}) {
      part_sum += m.at("tde_zones").at(zone).at("tde").get<double>();
      share_sum += m.at("tde_zones").at(zone).at("share").get<double>();
    }
    EXPECT_NEAR(part_sum, mode.tde.mean, 1e-9) << mode.name;
    EXPECT_NEAR(share_sum, 1.0, 1e-9) << mode.name;
  }
  EXPECT_EQ(json.at("options").at("region_dilation_px").get<int>(), 3);
  EXPECT_EQ(json.at("options").at("zone_rim_px").get<int>(), 2);
  EXPECT_EQ(json.at("options").at("flip_pixels_per_degree").get<double>(), 67.0);
  EXPECT_FALSE(json.at("head_masks").get<bool>());

  // metrics.png: 3 × 2 panels below the legend, not blank.
  const cv::Mat plot = cv::imread((out / "metrics.png").string());
  ASSERT_FALSE(plot.empty());
  EXPECT_EQ(plot.cols, 2 * options.plot.panel_width);
  EXPECT_GT(plot.rows, 3 * options.plot.panel_height);
  cv::Mat gray;
  cv::cvtColor(plot, gray, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(gray < 200), 1000);

  const std::string text = EvalSummaryText(summary);
  EXPECT_NE(text.find("full"), std::string::npos);
  EXPECT_NE(text.find("tDE by zone"), std::string::npos);
  EXPECT_NE(text.find("static"), std::string::npos);
  EXPECT_NE(text.find("PSNR capped"), std::string::npos) << text;
}

TEST(EvaluateTest, ResultsDoNotDependOnThreadCount) {
  const fs::path root = TempDir("eval_threads");
  const std::vector<EvalFrame> truth_frames = StaticTruth();
  const fs::path truth = Folder(root, "truth", truth_frames);
  const fs::path result =
      Folder(root, "result", Shifted(truth_frames, [](int t) { return t % 2 + (t == 3); }));
  EvalSummary one, all;
  {
    ThreadLimit limit(1);
    one = Evaluate(QuietOptions(), {{"r", result}}, truth, root / "out1");
  }
  all = Evaluate(QuietOptions(), {{"r", result}}, truth, root / "out2");
  for (int t = 0; t < kFrames; ++t) {
    const FrameMetrics &a = one.modes[0].frames[t], &b = all.modes[0].frames[t];
    EXPECT_EQ(a.psnr, b.psnr);
    EXPECT_EQ(a.ssim, b.ssim);
    if (t + 1 < kFrames) {
      EXPECT_EQ(a.tof, b.tof);
      EXPECT_EQ(a.tde, b.tde);
    }
  }
}

TEST(EvaluateTest, MismatchedFoldersAndBadNamesAreInputErrors) {
  const fs::path root = TempDir("eval_mismatch");
  const std::vector<EvalFrame> truth_frames = StaticTruth();
  const fs::path truth = Folder(root, "truth", truth_frames);
  const fs::path fewer =
      Folder(root, "fewer", std::vector<EvalFrame>(truth_frames.begin(), truth_frames.end() - 1));
  std::vector<EvalFrame> small;
  for (int t = 0; t < kFrames; ++t) {
    small.push_back({TexturedImage(1, cv::Size(64, 48)), ActorMask(cv::Size(64, 48))});
  }
  const fs::path smaller = Folder(root, "smaller", small);
  auto expect_error = [&](auto f, const std::vector<std::string>& parts) {
    try {
      f();
      FAIL() << "no exception";
    } catch (const InputError& e) {
      for (const std::string& part : parts) {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      }
    }
  };
  const fs::path out = root / "out";
  expect_error([&] { Evaluate(QuietOptions(), {{"a", fewer}}, truth, out); },
               {fewer.string(), truth.string()});
  expect_error([&] { Evaluate(QuietOptions(), {{"a", smaller}}, truth, out); },
               {smaller.string(), truth.string(), "64x48", "96x72"});
  expect_error([&] { Evaluate(QuietOptions(), {{"a", truth}, {"a", truth}}, truth, out); },
               {"'a'", "twice"});
  expect_error([&] { Evaluate(QuietOptions(), {{"a/b", truth}}, truth, out); }, {"a/b"});
  expect_error([&] { Evaluate(QuietOptions(), {}, truth, out); }, {"no result"});
  expect_error([&] { RunEvalCommand(QuietOptions(), {"=x"}, truth.string(), out.string()); },
               {"empty name"});
  EvalOptions bad = QuietOptions();
  bad.metrics.region_dilation_px = -2;
  expect_error([&] { Evaluate(bad, {{"a", truth}}, truth, out); }, {"region_dilation_px = -2"});
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

// Writes the head mask of every frame into folder/head_masks/, as `vbc studio render` does.
void WriteHeadMasks(const fs::path& folder, const std::vector<cv::Mat>& masks) {
  fs::create_directories(folder / "head_masks");
  for (size_t t = 0; t < masks.size(); ++t) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06zu.png", t);
    cv::imwrite((folder / "head_masks" / name).string(), masks[t]);
  }
}

TEST(EvaluateTest, HeadMetricsComeFromTheTruthsHeadMasks) {
  const fs::path root = TempDir("eval_head");
  const std::vector<EvalFrame> truth_frames = StaticTruth();
  const fs::path truth = Folder(root, "truth", truth_frames);
  // The head: the top of the ellipse actor; absent from the last frame (turned out of view).
  cv::Mat head(kSize, CV_8UC1, cv::Scalar(0));
  cv::rectangle(head, cv::Rect(0, 0, kSize.width, kSize.height / 3), cv::Scalar(255), cv::FILLED);
  head &= ActorMask(kSize);
  ASSERT_GT(cv::countNonZero(head), 100);
  std::vector<cv::Mat> heads(kFrames, head);
  heads.back() = cv::Mat(kSize, CV_8UC1, cv::Scalar(0));  // a new buffer (the others share one)
  WriteHeadMasks(truth, heads);
  // A result blurred on the head only, and the truth itself.
  std::vector<EvalFrame> soft_frames;
  for (const EvalFrame& f : truth_frames) {
    cv::Mat blurred;
    cv::GaussianBlur(f.bgr, blurred, cv::Size(0, 0), 2.0);
    cv::Mat bgr = f.bgr.clone();
    blurred.copyTo(bgr, head);
    soft_frames.push_back({bgr, f.mask});
  }
  const fs::path soft = Folder(root, "soft_head", soft_frames);
  const EvalSummary summary = Evaluate(QuietOptions(), {{"self", truth}, {"soft", soft}}, truth, root / "out");
  EXPECT_TRUE(summary.head_masks);
  const ModeSummary& self = summary.modes[0];
  const ModeSummary& s = summary.modes[1];
  for (int t = 0; t + 1 < kFrames; ++t) {
    EXPECT_EQ(self.frames[t].head.pixels, cv::countNonZero(head));
    EXPECT_EQ(self.frames[t].head.psnr, 100.0);
    EXPECT_NEAR(self.frames[t].head.ssim, 1.0, 1e-9);
    EXPECT_EQ(self.frames[t].head.detail_ratio, 1.0);
    EXPECT_EQ(self.frames[t].detail_ratio, 1.0);
    EXPECT_EQ(self.frames[t].flip, 0.0);
  }
  EXPECT_TRUE(std::isnan(self.frames.back().head.psnr));
  EXPECT_EQ(self.head_psnr.count, kFrames - 1);
  // The blurred head is worse on the head than on the whole actor, and less detailed.
  EXPECT_LT(s.head_psnr.mean, s.psnr.mean);
  EXPECT_LT(s.head_ssim.mean, s.ssim.mean);
  EXPECT_LT(s.head_detail_ratio.mean, s.detail_ratio.mean);
  EXPECT_LT(s.detail_ratio.mean, 1.0);
  EXPECT_GT(s.flip.mean, 0.0);
  const Json json = ReadJsonFile(root / "out" / "summary.json");
  const Json& h = json.at("modes").at("soft").at("head");
  EXPECT_EQ(h.at("frames").get<int>(), kFrames - 1);
  EXPECT_EQ(h.at("psnr").get<double>(), s.head_psnr.mean);
  EXPECT_EQ(h.at("min").at("detail_ratio").get<double>(), s.head_detail_ratio.min);
  const auto rows = ReadCsv(root / "out" / "per_frame_soft.csv");
  ExpectCsvValue(rows[1][7], s.frames[0].head.psnr);
  ExpectCsvValue(rows[1][9], s.frames[0].head.detail_ratio);
}

TEST(EvaluateTest, FramesWithoutActorAndSingleFramesAreSkippedNotZero) {
  const fs::path root = TempDir("eval_empty");
  std::vector<EvalFrame> frames = StaticTruth();
  frames.resize(2);
  frames[1].mask = cv::Mat(kSize, CV_8UC1, cv::Scalar(0));  // Actor absent (a new buffer: the
                                                           // frames share their pixels).
  const fs::path truth = Folder(root, "truth", frames);
  const EvalSummary summary = Evaluate(QuietOptions(), {{"r", truth}}, truth, root / "out");
  const ModeSummary& mode = summary.modes[0];
  EXPECT_EQ(mode.empty_region_frames, 1);
  EXPECT_TRUE(std::isnan(mode.frames[1].psnr));
  EXPECT_TRUE(std::isnan(mode.frames[1].ssim));
  EXPECT_TRUE(std::isnan(mode.frames[1].flip));
  EXPECT_TRUE(std::isnan(mode.frames[1].detail_ratio));
  EXPECT_EQ(mode.psnr.count, 1);
  EXPECT_EQ(mode.frames[0].tde, 0.0);  // The pair still has frame 0's region.
  const auto rows = ReadCsv(root / "out" / "per_frame_r.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[2][0], "1");
  EXPECT_TRUE(rows[2].size() < 2 || rows[2][1].empty());

  // One frame: no pair, so tof/tde are null in summary.json.
  const fs::path single = Folder(root, "single", {frames[0]});
  Evaluate(QuietOptions(), {{"r", single}}, single, root / "out1");
  const Json json = ReadJsonFile(root / "out1" / "summary.json");
  EXPECT_TRUE(json.at("modes").at("r").at("tof").is_null());
  EXPECT_TRUE(json.at("modes").at("r").at("tde").is_null());
  EXPECT_EQ(json.at("modes").at("r").at("psnr").get<double>(), 100.0);
}

TEST(EvaluateTest, ResultSpecsParseNameAndFolder) {
  EXPECT_EQ(ParseResultSpec("full=/tmp/r1").first, "full");
  EXPECT_EQ(ParseResultSpec("full=/tmp/r1").second, fs::path("/tmp/r1"));
  EXPECT_EQ(ParseResultSpec("/tmp/out/best_frame").first, "best_frame");
  EXPECT_EQ(ParseResultSpec("/tmp/out/static/").first, "static");
  // An '=' inside a path that is not preceded by a mode name belongs to the path.
  EXPECT_EQ(ParseResultSpec("/tmp/a=b").second, fs::path("/tmp/a=b"));
  EXPECT_THROW(ParseResultSpec("full="), InputError);
  EXPECT_THROW(ParseResultSpec(""), InputError);
}

TEST(MetricStatsTest, SkipsUndefinedValues) {
  const double nan = std::nan("");
  const MetricStats s = ComputeStats({1.0, nan, 3.0, 2.0});
  EXPECT_EQ(s.count, 3);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 3.0);
  EXPECT_EQ(ComputeStats({nan}).count, 0);
  EXPECT_TRUE(std::isnan(ComputeStats({}).mean));
}

TEST(PlotTest, NiceTicksCoverTheRange) {
  EXPECT_EQ(NiceTicks(0, 10, 5), (std::vector<double>{0, 2, 4, 6, 8, 10}));
  const std::vector<double> ticks = NiceTicks(0.93, 0.97, 4);
  ASSERT_GE(ticks.size(), 3u);
  EXPECT_GE(ticks.front(), 0.93);
  EXPECT_LE(ticks.back(), 0.97);
}

}  // namespace
}  // namespace vbc
