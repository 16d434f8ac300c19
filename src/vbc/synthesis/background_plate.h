// The background plate a synthesized frame is composited over (`vbc synth --background`, the
// Python module's `background=`): the options' colour, one image for every frame, a folder of
// frame_XXXXXX.png per target frame (e.g. the ground truth's backdrop/), or a colour "#rrggbb".
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vbc/synthesis/synth_options.h"

namespace vbc {

class BackgroundPlate {
 public:
  // `spec` as above (empty = the options' colour); a colour is stored in
  // options->scene.background_color. InputError naming `spec` when it is no image, folder or
  // colour, or an image is not `size`.
  BackgroundPlate(const std::string& spec, cv::Size size, SynthOptions* options);

  // InputError naming the missing plates of a folder among `frames` (before any work is done).
  void CheckFolder(const std::vector<int>& frames) const;

  // Target frame t's plate (CV_8UC3 of the target size), empty for the options' colour.
  cv::Mat At(int t) const;

 private:
  cv::Size size_;
  std::filesystem::path folder_;
  cv::Mat image_;
};

}  // namespace vbc
