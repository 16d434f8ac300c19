#include "vbc/exe/command_inputs.h"

#include <iostream>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "vbc/motion/joint_map.h"
#include "vbc/motion/motion_import.h"
#include "vbc/motion/resample.h"
#include "vbc/retrieval/plan_view.h"
#include "vbc/synthesis/synth_options_json.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/limits.h"

namespace vbc {
namespace fs = std::filesystem;

void WriteImage(const fs::path& path, const cv::Mat& image) {
  WriteFileAtomically(path, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw InputError(path.string(), "", "cannot write image (unsupported extension?)");
  });
}

// "WxH" -> width and height (both > 0); InputError naming the option otherwise.
void ParseImageSize(const std::string& text, const std::string& option, int* width, int* height) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream stream(text);
  if (!(stream >> w >> x >> h) || x != 'x' || w <= 0 || h <= 0 || !stream.eof()) {
    throw InputError(option + " '" + text + "': expected WxH, e.g. 640x480");
  }
  CheckImageSize("", option, w, h);
  *width = w;
  *height = h;
}

// Motion file -> motion on the actor's skeleton, optionally resampled and cut to a range.
Motion LoadMotionForActor(const Actor& actor, const fs::path& motion_file, const std::string& joint_map,
                          double fps, const std::string& frames, RetargetSummary* summary) {
  if (fps > 0) CheckFrameRate("", "--fps", fps);
  Motion source = ImportMotion(MotionImportOptions{}, motion_file);
  if (fps > 0) source = ResampleMotion(source, fps);
  RetargetOptions options;
  if (!joint_map.empty()) options.joint_map = ReadJointMap(joint_map);
  Motion motion = RetargetMotion(options, source, actor, summary);
  if (!frames.empty()) motion = SelectFrames(motion, ParseFrameRange(frames, "--frames"));
  return motion;
}

// `vbc synth --options FILE`: the tuning options from FILE (an options object or a summary.json);
// the scene's light and backdrop colour it gives replace what synthesis would estimate.
void ApplySynthOptionsFile(const std::string& file, SynthCommandOptions* options) {
  if (file.empty()) return;
  const Json json = ReadSynthOptionsJson(file);
  options->synth = SynthOptionsFromJson(json, file, options->synth);
  const SceneOptionsGiven given = SceneGivenBy(json);
  options->shadow_light_given = given.light_dir;
  options->background_color_given = given.background_color;
}

void RetrieveForRun(const RetrievalOptions& retrieval, const std::string& database, const std::string& query,
                    const std::string& actor, int threads, SynthCommandOptions* synth) {
  CheckSynthOutput(*synth, database);  // before the retrieval writes OUT/plan.json
  RetrieveCommandOptions r;
  r.database = database;
  r.query = query;
  r.actor = actor;
  r.output = synth->output / "plan.json";
  r.threads = threads;
  r.retrieval = retrieval;
  r.timeline = synth->output / "plan.png";
  std::cout << PlanText(RunRetrieve(r), false);
  synth->plan = r.output;
  synth->database = database;
  synth->actor = actor;
}

}  // namespace vbc
