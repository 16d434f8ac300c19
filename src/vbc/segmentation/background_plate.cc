#include "vbc/segmentation/background_plate.h"

#include <algorithm>

#include <fmt/format.h>

#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"

namespace vbc {

cv::Mat MedianPlate(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) throw InputError("", "", "a median plate needs at least one frame");
  const cv::Mat& first = frames.front();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].type() != CV_8UC3 || frames[i].size() != first.size())
      throw InputError("", fmt::format("frame {} of the median", i),
                       fmt::format("must be an 8-bit colour image of {}x{}", first.cols, first.rows));
  }
  cv::Mat plate(first.size(), CV_8UC3);
  const int n = static_cast<int>(frames.size());
  const int middle = (n - 1) / 2;
  ParallelFor(first.rows, [&](int64_t y) {
    std::vector<uint8_t> values(n);
    uint8_t* out = plate.ptr<uint8_t>(static_cast<int>(y));
    for (int x = 0; x < first.cols * 3; ++x) {
      for (int i = 0; i < n; ++i) values[i] = frames[i].ptr<uint8_t>(static_cast<int>(y))[x];
      std::nth_element(values.begin(), values.begin() + middle, values.end());
      out[x] = values[middle];
    }
  });
  return plate;
}

std::vector<int> SpreadFrames(int num_frames, int count) {
  std::vector<int> frames;
  if (num_frames <= 0 || count <= 0) return frames;
  count = std::min(count, num_frames);
  for (int i = 0; i < count; ++i) {
    const int f = count == 1 ? num_frames / 2 : static_cast<int>((static_cast<int64_t>(i) * (num_frames - 1)) / (count - 1));
    if (frames.empty() || frames.back() != f) frames.push_back(f);
  }
  return frames;
}

}  // namespace vbc
