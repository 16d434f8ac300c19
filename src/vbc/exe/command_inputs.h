// What several `vbc` commands read from their parsed options (kept out of main.cc, the one
// translation unit that includes CLI11): image sizes, motions for an actor, synthesis options
// files, and an image written atomically.
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include "vbc/body/actor.h"
#include "vbc/motion/motion.h"
#include "vbc/motion/retarget.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/synthesis/synth_command.h"

namespace vbc {

// Writes an image (.png/.jpg) atomically; InputError naming the file when it cannot be written.
void WriteImage(const std::filesystem::path& path, const cv::Mat& image);

// "WxH" -> width and height (both > 0); InputError naming the option otherwise.
void ParseImageSize(const std::string& text, const std::string& option, int* width, int* height);

// Motion file -> motion on the actor's skeleton, optionally resampled and cut to a range.
Motion LoadMotionForActor(const Actor& actor, const std::filesystem::path& motion_file, const std::string& joint_map,
                          double fps, const std::string& frames, RetargetSummary* summary);

// `vbc synth --options FILE`: the tuning options from FILE (an options object or a summary.json);
// the scene's light and backdrop colour it gives replace what synthesis would estimate.
void ApplySynthOptionsFile(const std::string& file, SynthCommandOptions* options);

// `vbc run`: checks the output folder, retrieves into OUT/plan.json (and its timeline OUT/plan.png)
// and prints the plan; the synthesis then reads that plan from `database` with `actor`.
void RetrieveForRun(const RetrievalOptions& retrieval, const std::string& database, const std::string& query,
                    const std::string& actor, int threads, SynthCommandOptions* synth);

}  // namespace vbc
