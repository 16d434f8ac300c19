// Generated inputs of a report, for report_test and the screenshot test: a ground-truth folder
// (RGBA frames, masks/, backdrop/), two results (full: 1 px off, static: 3 px off and noisier),
// their summary.json files, a `vbc eval` run over them and a small plan.json.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "vbc/eval/eval_test_util.h"
#include "vbc/eval/evaluate.h"
#include "vbc/util/json_io.h"

namespace vbc::testing {

struct ReportFixture {
  std::filesystem::path truth, eval, plan;
  std::vector<std::pair<std::string, std::filesystem::path>> results;
  int frames = 0;
};

// A plan of `frames` target frames: sequence 0 (walk cam02) over the first half, then
// frame-to-sequence holds of run cam05. Strings carry HTML specials to test escaping.
inline Json ReportTestPlan(int frames) {
  Json plan = {{"format", "vbc-plan"}, {"version", 1}, {"database", "/abs/db<&>"},
               {"query", "/abs/query.json"}};
  const int s2s = frames / 2;
  plan["options"] = {{"lambda", 2.0}, {"num_candidates", 100}, {"min_sequence_length", 10},
                     {"alpha_rank", 0.005}, {"note", "<i>escaped</i>"}};
  plan["summary"] = {{"frames", frames},      {"seq_to_seq_frames", s2s},
                     {"frame_to_seq_frames", frames - s2s}, {"sequences", 1},
                     {"transitions", 0},      {"holds", 1},
                     {"ms_per_frame", 0.5},   {"stage_ms", {{"candidates", 3.0}, {"matching", 1.0}}}};
  plan["sequences"] = Json::array();
  plan["frames"] = Json::array();
  for (int t = 0; t < frames; ++t) {
    const bool seq = t < s2s;
    Json match = {{"db_sequence", seq ? "walk_dir000" : "run_dir000"},
                  {"db_sequence_id", seq ? 0 : 1},
                  {"frame", seq ? 100 + t : 60},
                  {"camera", seq ? "cam02" : "cam05"},
                  {"camera_index", seq ? 2 : 5},
                  {"rank", 1},
                  {"V", 800 - 5 * t},
                  {"D", 0.01 * t}};
    plan["frames"].push_back({{"target", t},
                              {"how", seq ? "sequence_to_sequence" : "frame_to_sequence"},
                              {"sequence", seq ? Json(0) : Json(nullptr)},
                              {"hold_start", seq ? Json(nullptr) : Json(s2s)},
                              {"match", match}});
  }
  return plan;
}

inline Json ReportTestSynthSummary(const std::string& mode, int frames) {
  return {{"frames", frames},
          {"mode", mode},
          {"ms_per_frame", mode == "full" ? 80.5 : 20.25},
          {"setup_ms", 300.0},
          {"threads", 0},
          {"stage_ms", {{"body", 40.0}, {"composite", 10.0}, {"static", mode == "full" ? 1.0 : 9.0}}},
          {"holes", {{"silhouette_pixels", 1000}, {"unfilled_pixels", 0}}},
          {"options", {{"mode", mode}, {"deghost_px", 5}, {"mls", {{"kind", "rigid"}, {"alpha", 2.0}}},
                       {"label", "<b>bold</b> & \"quoted\""}}}};
}

// Writes everything under `dir` (emptied first). `static_summary`: whether the static result gets
// a summary.json (false tests the "no summary.json" note).
inline ReportFixture MakeReportFixture(const std::filesystem::path& dir, int frames = 6,
                                       cv::Size size = {160, 120}, bool static_summary = true) {
  namespace fs = std::filesystem;
  fs::remove_all(dir);
  fs::create_directories(dir);
  ReportFixture fx;
  fx.frames = frames;
  fx.truth = dir / "gt";
  std::vector<EvalFrame> truth, full, stat;
  const cv::Mat backdrop = TexturedImage(99, size, 90, 160);
  for (int t = 0; t < frames; ++t) {
    // The actor drifts right; its texture changes a little per frame.
    EvalFrame f{TexturedImage(7 + t, size), ActorMask(size)};
    f = ShiftFrame(f, t);
    truth.push_back(f);
    EvalFrame a = ShiftFrame(f, 1), b = ShiftFrame(f, 3);
    cv::Mat noise(size, CV_8UC3);
    cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(24));
    b.bgr += noise;
    // Results are composited over the backdrop (as vbc synth --background GT/backdrop does).
    backdrop.copyTo(a.bgr, a.mask == 0);
    backdrop.copyTo(b.bgr, b.mask == 0);
    full.push_back(a);
    stat.push_back(b);
  }
  WriteRgbaFrames(fx.truth, truth);
  fs::create_directories(fx.truth / "masks");
  fs::create_directories(fx.truth / "backdrop");
  for (int t = 0; t < frames; ++t) {
    char name[32];
    std::snprintf(name, sizeof(name), "frame_%06d.png", t);
    cv::imwrite((fx.truth / "masks" / name).string(), truth[t].mask);
    cv::imwrite((fx.truth / "backdrop" / name).string(), backdrop);
  }
  fx.results = {{"full", dir / "full"}, {"static", dir / "static"}};
  WriteRgbaFrames(dir / "full", full);
  WriteRgbaFrames(dir / "static", stat);
  WriteJsonFile(dir / "full" / "summary.json", ReportTestSynthSummary("full", frames));
  if (static_summary)
    WriteJsonFile(dir / "static" / "summary.json", ReportTestSynthSummary("static", frames));
  fx.eval = dir / "eval";
  EvalOptions eval_options;
  eval_options.progress.quiet = true;
  Evaluate(eval_options, fx.results, fx.truth, fx.eval);
  fx.plan = dir / "plan.json";
  WriteJsonFile(fx.plan, ReportTestPlan(frames));
  return fx;
}

}  // namespace vbc::testing
