#include "vbc/synthesis/background_plate.h"

#include <fmt/ranges.h>

#include <cstdio>
#include <opencv2/imgcodecs.hpp>

#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

BackgroundPlate::BackgroundPlate(const std::string& spec, cv::Size size, SynthOptions* options)
    : size_(size) {
  if (spec.empty()) return;
  if (spec[0] == '#') {
    unsigned r = 0, g = 0, b = 0;
    if (spec.size() != 7 || std::sscanf(spec.c_str(), "#%02x%02x%02x", &r, &g, &b) != 3)
      VBC_THROW_INPUT("--background '{}': a colour is #rrggbb", spec);
    options->scene.background_color = cv::Vec3b(b, g, r);
    return;
  }
  if (fs::is_directory(spec)) {
    folder_ = spec;
    return;
  }
  if (!fs::exists(spec))
    VBC_THROW_INPUT("--background '{}': no such image, folder or #rrggbb colour", spec);
  image_ = cv::imread(spec, cv::IMREAD_COLOR);
  if (image_.empty()) throw InputError(spec, "", "cannot decode the background image");
  if (image_.size() != size)
    throw InputError(spec, "",
                     fmt::format("background is {}x{}, the target frames {}x{}", image_.cols,
                                 image_.rows, size.width, size.height));
}

void BackgroundPlate::CheckFolder(const std::vector<int>& frames) const {
  if (folder_.empty()) return;
  std::vector<std::string> missing;
  for (int t : frames) {
    const fs::path file = folder_ / fmt::format("frame_{:06d}.png", t);
    if (!fs::is_regular_file(file)) missing.push_back(file.filename().string());
  }
  if (missing.empty()) return;
  const size_t shown = std::min<size_t>(missing.size(), 5);
  throw InputError(
      folder_.string(), "",
      fmt::format("{} background plate(s) missing for the frames to render: {}{}", missing.size(),
                  fmt::join(missing.begin(), missing.begin() + shown, ", "),
                  missing.size() > shown ? ", ..." : ""));
}

cv::Mat BackgroundPlate::At(int t) const {
  if (!folder_.empty()) {
    const fs::path file = folder_ / fmt::format("frame_{:06d}.png", t);
    cv::Mat m = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (m.empty()) throw InputError(file.string(), "", "missing or undecodable background plate");
    if (m.size() != size_)
      throw InputError(file.string(), "",
                       fmt::format("background is {}x{}, the target frames {}x{}", m.cols, m.rows,
                                   size_.width, size_.height));
    return m;
  }
  return image_;
}

}  // namespace vbc
