#include "vbc/demo/three_modes.h"

#include "vbc/synthesis/synth_command.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

const std::vector<std::pair<std::string, SynthMode>>& ThreeModes() {
  static const std::vector<std::pair<std::string, SynthMode>> modes = {
      {"full", SynthMode::kFull}, {"static", SynthMode::kStatic}, {"best-frame", SynthMode::kBestFrame}};
  return modes;
}

ThreeModesResult SynthesizeThreeModes(const fs::path& plan, const std::string& background, const fs::path& out,
                                      int threads, bool quiet) {
  ThreeModesResult result;
  for (const auto& [name, mode] : ThreeModes()) {
    Timer timer;
    fs::remove_all(out / name);
    SynthCommandOptions synth;
    synth.plan = plan;
    synth.output = out / name;
    synth.background = background;
    synth.synth.mode = mode;
    synth.threads = threads;
    synth.quiet = quiet;
    result.synth_summaries[name] = RunSynth(synth);
    result.seconds["synth_" + name] = timer.ElapsedSeconds();
    result.results.emplace_back(name, out / name);
  }
  return result;
}

}  // namespace vbc
