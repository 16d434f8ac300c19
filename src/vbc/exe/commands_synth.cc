#include "vbc/exe/commands_synth.h"

#include <iostream>

#include "vbc/exe/command_helpers.h"
#include "vbc/exe/command_inputs.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/plan_view.h"
#include "vbc/synthesis/synth_shards.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {

namespace {

// The options `vbc synth` and `vbc run` synthesize with: the options file, then the switches.
SynthCommandOptions EffectiveSynthOptions(const SynthArgs& args, int threads) {
  SynthCommandOptions options = args.synth;
  options.threads = threads;
  ApplySynthOptionsFile(args.options_file, &options);
  SynthOptions& so = options.synth;
  so.mode = SynthModeFromString(args.mode);
  options.write_video = !args.no_video;
  // The switches override the options file.
  if (args.no_color_adjust) so.body.color_adjust = false;
  if (args.no_temporal_blend) so.transition.enabled = false;
  if (args.no_color_match) so.color_match.enabled = false;
  if (args.no_head) so.head.enabled = false;
  if (args.no_relight) so.relight.enabled = false;
  if (args.no_part_lighting) so.relight.per_part = false;
  if (args.debug_layers) so.debug_layers = true;
  return options;
}

int SynthesizeAndLog(const SynthCommandOptions& options) {
  const Json summary = RunSynth(options);
  VBC_LOG_INFO("wrote {} frames ({}) to {} ({:.1f} ms/frame)", summary["frames"].get<int>(),
               summary["mode"].get<std::string>(), options.output.string(),
               summary["ms_per_frame"].get<double>());
  return 0;
}

}  // namespace

int RetrieveCommand(const RetrieveArgs& args, int threads) {
  RetrieveCommandOptions options = args.retrieve;
  options.threads = threads;
  options.retrieval.blend_holds = !args.no_blend_holds;
  const Plan plan = RunRetrieve(options);
  std::cout << PlanText(plan, false);
  VBC_LOG_INFO(
      "wrote {}: {} frames, {} sequence-to-sequence, {} frame-to-sequence, {} sequences, {:.3f} "
      "ms/frame",
      options.output.string(), plan.num_frames(), plan.NumSequenceFrames(),
      plan.NumFrameToSequenceFrames(), plan.sequences.size(), plan.run.ms_per_frame.value_or(0));
  return 0;
}

int PlanShowCommand(const PlanShowArgs& args) {
  const Plan plan = ReadPlan(args.plan);
  PrintJsonOrText(args.json, PlanToJson(plan)["summary"], PlanText(plan, args.per_frame));
  if (!args.output.empty()) {
    WritePlanTimeline(PlanTimelineOptions{}, plan, args.output);
    VBC_LOG_INFO("wrote {}", args.output);
  }
  return 0;
}

int SynthCommand(const SynthArgs& args, int threads) {
  if (args.assemble) {
    const Json summary = AssembleSynth({args.synth.output, !args.no_video, args.synth.overwrite});
    VBC_LOG_INFO("assembled {} frames of {} ranges in {}", summary["frames"].get<int>(),
                 summary["assembled_from"].get<int>(), args.synth.output.string());
    return 0;
  }
  SynthCommandOptions options = EffectiveSynthOptions(args, threads);
  if (options.plan.empty())
    throw InputError("vbc synth: --plan is required (or --assemble -o OUT)");
  if (!args.shard.empty()) options.shard = ParseShardSpec(args.shard);
  return SynthesizeAndLog(options);
}

int RunCommand(const RunArgs& args, int threads) {
  SynthCommandOptions options = EffectiveSynthOptions(args.synth, threads);
  RetrievalOptions retrieval = args.retrieval;
  retrieval.blend_holds = !args.no_blend_holds;
  RetrieveForRun(retrieval, args.database, args.query, args.actor, threads, &options);
  return SynthesizeAndLog(options);
}

}  // namespace vbc
