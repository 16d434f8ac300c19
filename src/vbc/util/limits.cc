#include "vbc/util/limits.h"

#include <fmt/format.h>

#include <cmath>

#include "vbc/util/exception.h"

namespace vbc {

void CheckImageSize(const std::string& source, const std::string& field, int64_t width,
                    int64_t height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide) {
    throw InputError(source, field,
                     fmt::format("image size {}x{} is outside the allowed 1x1 to {}x{} pixels",
                                 width, height, kMaxImageSide, kMaxImageSide));
  }
}

void CheckFrameRate(const std::string& source, const std::string& field, double fps) {
  if (!(fps >= kMinFrameRate && fps <= kMaxFrameRate)) {
    throw InputError(source, field,
                     fmt::format("frame rate {:g} fps is outside the allowed [{:g}, {:g}]", fps,
                                 kMinFrameRate, kMaxFrameRate));
  }
}

}  // namespace vbc
