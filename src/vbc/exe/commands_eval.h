// `vbc eval`, `vbc eval holdout`, `vbc report`, `vbc compare` and `vbc demo`: what each command
// does with its parsed options (main.cc declares the options; CLI11 stays there).
#pragma once

#include <string>
#include <vector>

#include "vbc/demo/compare_video.h"
#include "vbc/demo/demo.h"
#include "vbc/demo/holdout.h"
#include "vbc/eval/evaluate.h"
#include "vbc/report/report.h"

namespace vbc {

struct EvalArgs {
  std::vector<std::string> results;  // --result name=FOLDER, repeatable
  std::string truth;                 // --truth
  EvalOptions eval;
  std::string output;  // -o
};
// InputError unless --result, --truth and -o are all given.
int EvalCommand(const EvalArgs& args);

// `threads` is the global --threads.
int HoldoutCommand(const HoldoutOptions& options, int threads);

struct ReportArgs {
  ReportOptions report;              // auto frames, title, tile height, heat scale
  std::string eval, truth, plan;     // --eval, --truth, --plan
  std::vector<std::string> results;  // --result name=FOLDER, repeatable
  std::string frames;                // --frames 0,30,60
  std::string output;                // -o: report.html
};
int ReportCommand(const ReportArgs& args);

struct CompareArgs {
  CompareVideoOptions compare;      // fps, tile scale
  std::vector<std::string> inputs;  // --input label=FOLDER, repeatable
  std::string crop;                 // --crop WxH+X+Y
  int frame = -1;                   // --frame: one image of this frame instead of the video
  std::string output;               // -o
};
int CompareCommand(const CompareArgs& args);

int DemoCommand(const DemoOptions& options, int threads);

}  // namespace vbc
