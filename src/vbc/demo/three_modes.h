// The three modes of the paper's user study, synthesized from one plan into OUT/<mode>/ (`vbc
// demo`, `vbc eval holdout`): full (the method), static (F_static only) and best-frame.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vbc/synthesis/synth.h"
#include "vbc/util/json_io.h"

namespace vbc {

// (name, mode) in display order: full, static, best-frame.
const std::vector<std::pair<std::string, SynthMode>>& ThreeModes();

struct ThreeModesResult {
  std::vector<std::pair<std::string, std::filesystem::path>> results;  // (name, folder), in order
  Json synth_summaries = Json::object();                               // name -> RunSynth's summary
  Json seconds = Json::object();                                       // "synth_<name>" -> wall seconds
};

// Synthesizes `plan` in the three modes over `background` (a vbc synth --background value) into
// out/full, out/static, out/best-frame (each replaced).
ThreeModesResult SynthesizeThreeModes(const std::filesystem::path& plan, const std::string& background,
                                      const std::filesystem::path& out, int threads, bool quiet);

}  // namespace vbc
