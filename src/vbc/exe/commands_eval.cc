#include "vbc/exe/commands_eval.h"

#include <filesystem>
#include <iostream>
#include <utility>

#include "vbc/exe/command_helpers.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

int EvalCommand(const EvalArgs& args) {
  if (args.results.empty() || args.truth.empty() || args.output.empty())
    throw InputError("", "vbc eval",
                     "--result, --truth and -o are required (or vbc eval holdout ...)");
  const EvalSummary summary = RunEvalCommand(args.eval, args.results, args.truth, args.output);
  std::cout << EvalSummaryText(summary);
  return 0;
}

int HoldoutCommand(const HoldoutOptions& options, int threads) {
  HoldoutOptions run = options;
  run.threads = threads;
  RunHoldout(run);
  return 0;
}

int ReportCommand(const ReportArgs& args) {
  ReportOptions options = args.report;
  ReportInputs inputs;
  inputs.eval_dir = args.eval;
  inputs.truth = args.truth;
  inputs.plan = args.plan;
  for (const std::string& spec : args.results) inputs.results.push_back(ParseResultSpec(spec));
  if (!args.frames.empty()) options.frames = ParseFrameList(args.frames, "--frames");
  const ReportSummary summary = WriteReport(options, inputs, args.output);
  for (const std::string& note : summary.notes) VBC_LOG_WARN("report: {}", note);
  std::string frames_text;
  for (const int f : summary.frames)
    frames_text += (frames_text.empty() ? "" : ",") + std::to_string(f);
  VBC_LOG_INFO("wrote {} ({:.1f} MB, {} images, frames {}) in {:.1f} s", summary.file.string(),
               summary.bytes / 1e6, summary.images, frames_text, summary.seconds);
  return 0;
}

int CompareCommand(const CompareArgs& args) {
  CompareVideoOptions options = args.compare;
  std::vector<std::pair<std::string, fs::path>> inputs;
  for (const std::string& spec : args.inputs) inputs.push_back(ParseResultSpec(spec));
  if (!args.crop.empty()) options.crop = ParseCrop(args.crop, "--crop");
  if (args.frame >= 0) {
    WriteCompareImage(options, inputs, args.frame, args.output);
    VBC_LOG_INFO("wrote {}: frame {}, {} tiles", args.output, args.frame, inputs.size());
  } else {
    const int frames = WriteCompareVideo(options, inputs, args.output);
    VBC_LOG_INFO("wrote {}: {} frames, {} tiles", args.output, frames, inputs.size());
  }
  return 0;
}

int DemoCommand(const DemoOptions& options, int threads) {
  DemoOptions run = options;
  run.threads = threads;
  RunDemo(run);
  return 0;
}

}  // namespace vbc
