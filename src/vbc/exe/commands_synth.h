// `vbc retrieve`, `vbc plan show`, `vbc synth` and `vbc run`: what each command does with its
// parsed options (main.cc declares the options; CLI11 stays there).
#pragma once

#include <string>

#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth_command.h"

namespace vbc {

struct RetrieveArgs {
  RetrieveCommandOptions retrieve;  // database, query, actor, output, timeline, retrieval options
  bool no_blend_holds = false;      // --no-blend-holds
};
// `threads` is the global --threads.
int RetrieveCommand(const RetrieveArgs& args, int threads);

struct PlanShowArgs {
  std::string plan;
  bool per_frame = false;  // --frames: one line per target frame
  bool json = false;
  std::string output;  // -o: the timeline picture (empty: none)
};
int PlanShowCommand(const PlanShowArgs& args);

// The synthesis options of `vbc synth` and `vbc run`.
struct SynthArgs {
  SynthCommandOptions synth;  // plan, database, actor, output, background, frames, ...
  std::string mode = "full";  // --mode
  std::string options_file;   // --options: tuning options (JSON)
  // The switches; they override the options file.
  bool no_color_adjust = false, no_temporal_blend = false,
       no_color_match = false, no_head = false, no_relight = false, no_part_lighting = false,
       debug_layers = false, no_video = false;
  std::string shard;      // --shard I/N (vbc synth only)
  bool assemble = false;  // --assemble (vbc synth only)
};
int SynthCommand(const SynthArgs& args, int threads);

struct RunArgs {
  SynthArgs synth;                     // without plan, shard and assemble
  std::string database, query, actor;  // --db, --query, --actor
  RetrievalOptions retrieval;
  bool no_blend_holds = false;  // --no-blend-holds
};
int RunCommand(const RunArgs& args, int threads);

}  // namespace vbc
