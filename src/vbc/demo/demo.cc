#include "vbc/demo/demo.h"

#include <fmt/format.h>

#include <cstdio>

#include "vbc/actor/actor_gltf.h"
#include "vbc/actor/sample_actor.h"
#include "vbc/database/catalog.h"
#include "vbc/demo/compare_video.h"
#include "vbc/demo/three_modes.h"
#include "vbc/eval/evaluate.h"
#include "vbc/pipeline/capture.h"
#include "vbc/pipeline/ground_truth.h"
#include "vbc/query/query.h"
#include "vbc/report/report.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth_command.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/timer.h"

namespace vbc {

namespace fs = std::filesystem;

void DemoOptions::Check() const {
  if (output.empty()) VBC_THROW_INPUT("demo: the output folder is empty");
  if (database_frames < 10) VBC_THROW_INPUT("demo: database_frames {} must be >= 10", database_frames);
  if (directions < 1 || directions > 36) VBC_THROW_INPUT("demo: directions {} must be in 1..36", directions);
  if (query_frames < 2) VBC_THROW_INPUT("demo: query_frames {} must be >= 2", query_frames);
  for (const fs::path& f : {query_motion, sample_mesh}) {
    if (!fs::is_regular_file(f))
      throw InputError(f.string(), "", "not found (install Debian's assimp-testmodels package)");
  }
}

namespace {

constexpr int kSteps = 8;

// Prints the step header (stdout, so that it interleaves with the tables the demo prints).
void Step(const DemoOptions& o, int step, const std::string& what) {
  if (o.quiet) return;
  std::printf("\n[%d/%d] %s\n", step, kSteps, what.c_str());
  std::fflush(stdout);
}

void CopyAtomically(const fs::path& from, const fs::path& to) {
  WriteFileAtomically(to, [&](const fs::path& tmp) {
    fs::copy_file(from, tmp, fs::copy_options::overwrite_existing);
  });
}

}  // namespace

Json RunDemo(const DemoOptions& o) {
  o.Check();
  Timer total;
  const fs::path out = o.output;
  CreateFolder(out);
  Json summary;
  Json seconds;

  // 1. The sample actor (reused when a previous run wrote it).
  Step(o, 1, "the sample actor from Debian's MakeHuman mesh");
  Timer timer;
  const fs::path actor_file = out / "sample.glb";
  if (!fs::exists(actor_file)) {
    SampleActorOptions sample;
    sample.mesh_file = o.sample_mesh;
    const Actor built = BuildSampleActor(sample, nullptr);
    SaveActorGlb(built, actor_file);
  }
  const Actor actor = LoadActor(actor_file);
  seconds["actor"] = timer.ElapsedSeconds();
  if (!o.quiet) std::printf("    %s: %d vertices, %d joints\n", actor_file.c_str(), actor.mesh.num_vertices(), actor.skeleton.num_joints());

  // 2. The database.
  Step(o, 2, fmt::format("the virtual studio films it: built-in motions x {} directions x {} frames, rig small8",
                         o.directions, o.database_frames));
  timer.Restart();
  CaptureOptions capture;
  capture.rig = "small8";
  capture.motions = {"builtin:all"};
  capture.directions = o.directions;
  capture.frames = std::to_string(o.database_frames);
  capture.quiet = o.quiet;
  const CaptureSummary captured = CaptureDatabase(capture, actor, out / "db");
  seconds["capture"] = timer.ElapsedSeconds();
  if (!o.quiet) std::printf("    %s\n", captured.ToText().c_str());

  // 3. The query and 4. its ground truth.
  Step(o, 3, fmt::format("query: {} at 30 fps, {} frames, orbiting camera", o.query_motion.filename().string(), o.query_frames));
  QueryCreateOptions query_options;
  query_options.fps = 30;
  query_options.frames = fmt::format("0:{}", o.query_frames);
  const Query query = CreateQuery(query_options, actor, o.query_motion, "orbit");
  WriteQuery(out / "query.json", query);
  Step(o, 4, "ground truth: the studio renders the query");
  timer.Restart();
  fs::remove_all(out / "ground_truth");
  GroundTruthOptions gt;
  gt.quiet = o.quiet;
  RenderGroundTruth(gt, actor, query, out / "ground_truth");
  seconds["ground_truth"] = timer.ElapsedSeconds();

  // 5. Retrieval.
  Step(o, 5, "retrieval (paper §5): plan.json, plan.png");
  timer.Restart();
  RetrieveCommandOptions retrieve;
  retrieve.database = out / "db";
  retrieve.query = out / "query.json";
  retrieve.output = out / "plan.json";
  retrieve.timeline = out / "plan.png";
  retrieve.threads = o.threads;
  retrieve.quiet = o.quiet;
  const Plan plan = RunRetrieve(retrieve);
  seconds["retrieve"] = timer.ElapsedSeconds();
  if (!o.quiet) {
    std::printf("    %d frames: %d sequence-to-sequence in %d sequences, %d frame-to-sequence\n", plan.num_frames(),
                plan.NumSequenceFrames(), static_cast<int>(plan.sequences.size()), plan.NumFrameToSequenceFrames());
  }

  // 6. Synthesis in the three modes.
  Step(o, 6, "synthesis (paper §6): full, static, best-frame");
  const ThreeModesResult synthesized =
      SynthesizeThreeModes(out / "plan.json", (out / "ground_truth" / "backdrop").string(), out, o.threads, o.quiet);
  Json synth_ms;
  for (const auto& [name, folder] : synthesized.results) {
    const Json& s = synthesized.synth_summaries.at(name);
    synth_ms[name] = s.at("ms_per_frame");
    seconds["synth_" + name] = synthesized.seconds.at("synth_" + name);
    if (!o.quiet) std::printf("    %s: %.1f ms per frame\n", name.c_str(), s.at("ms_per_frame").get<double>());
  }

  // 7. Evaluation.
  Step(o, 7, "evaluation against the ground truth");
  timer.Restart();
  EvalOptions eval_options;
  eval_options.progress.quiet = o.quiet;
  const std::vector<std::pair<std::string, fs::path>>& results = synthesized.results;
  const EvalSummary eval = Evaluate(eval_options, results, out / "ground_truth", out / "eval");
  seconds["eval"] = timer.ElapsedSeconds();

  // 8. The videos and the report.
  Step(o, 8, "video.mp4, compare.mp4, report.html");
  timer.Restart();
  CopyAtomically(out / "full" / "video.mp4", out / "video.mp4");
  CompareVideoOptions compare;
  compare.fps = query.fps;
  compare.quiet = o.quiet;
  std::vector<std::pair<std::string, fs::path>> tiles = {{"truth", out / "ground_truth"}};
  for (const auto& m : results) tiles.emplace_back(m);
  WriteCompareVideo(compare, tiles, out / "compare.mp4");
  ReportOptions report_options;
  report_options.title = "vbc demo: the sample actor boxing, from an orbiting camera";
  ReportInputs report_inputs;
  report_inputs.eval_dir = out / "eval";
  report_inputs.truth = out / "ground_truth";
  report_inputs.results = results;
  report_inputs.plan = out / "plan.json";
  WriteReport(report_options, report_inputs, out / "report.html");
  seconds["outputs"] = timer.ElapsedSeconds();
  seconds["total"] = total.ElapsedSeconds();

  summary["format"] = "vbc-demo";
  summary["output"] = out.string();
  summary["database"] = {{"frames", captured.frames_total}, {"directions", o.directions},
                         {"frames_per_motion", o.database_frames}, {"rig", "small8"}};
  summary["query"] = {{"motion", o.query_motion.string()}, {"frames", o.query_frames}, {"fps", query.fps}};
  summary["plan"] = PlanToJson(plan).at("summary");
  summary["metrics"] = EvalSummaryJson(eval_options, eval).at("modes");
  summary["synth_ms_per_frame"] = synth_ms;
  summary["seconds"] = seconds;
  WriteBytesAtomically(out / "summary.json", summary.dump(2) + "\n");

  if (!o.quiet) {
    std::printf("\n%s", EvalSummaryText(eval).c_str());
    std::printf(
        "\nDone in %.0f s. In %s:\n"
        "  video.mp4     the synthesized video (full mode)\n"
        "  compare.mp4   truth | full | static | best-frame, side by side\n"
        "  report.html   metrics, plots, retrieval timeline, frame strips, timings (open in a browser)\n"
        "  plan.json     the retrieval plan (vbc plan show %s)\n"
        "  eval/         per-frame metrics (CSV), metrics.png\n"
        "  full/ static/ best-frame/   RGBA frames and summary.json of each mode\n"
        "  ground_truth/ db/ sample.glb query.json summary.json\n",
        seconds["total"].get<double>(), out.c_str(), (out / "plan.json").c_str());
  }
  return summary;
}

}  // namespace vbc
