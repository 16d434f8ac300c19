#include "vbc/database/plate_files.h"

#include <algorithm>
#include <array>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/database/catalog.h"
#include "vbc/util/exception.h"
#include "vbc/util/parallel.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

cv::Mat ReadPlateImage(const fs::path& file, const Camera& camera) {
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(file.string(), "", "cannot be decoded as an image");
  if (image.cols != camera.width || image.rows != camera.height)
    throw InputError(file.string(), fmt::format("camera '{}' plate", camera.name),
                     fmt::format("is {}x{}, the camera's images are {}x{}", image.cols, image.rows, camera.width, camera.height));
  return image;
}

void CheckMedianFrames(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) throw InputError("", "", "a median plate needs at least one frame");
  const cv::Mat& first = frames.front();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].type() != CV_8UC3 || frames[i].size() != first.size())
      throw InputError("", fmt::format("frame {} of the median", i),
                       fmt::format("must be an 8-bit colour image of {}x{}", first.cols, first.rows));
  }
}

}  // namespace

cv::Mat MedianPlate(const std::vector<cv::Mat>& frames) {
  CheckMedianFrames(frames);
  const cv::Mat& first = frames.front();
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

cv::Mat MedianPlateExcluding(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& excluded, int min_free,
                             cv::Mat* fallback) {
  CheckMedianFrames(frames);
  const cv::Mat& first = frames.front();
  if (excluded.size() != frames.size())
    throw InputError("", "", fmt::format("a median plate of {} frames was given {} exclusion masks", frames.size(), excluded.size()));
  for (size_t i = 0; i < excluded.size(); ++i) {
    if (excluded[i].type() != CV_8UC1 || excluded[i].size() != first.size())
      throw InputError("", fmt::format("exclusion mask {} of the median", i),
                       fmt::format("must be an 8-bit grey image of {}x{}", first.cols, first.rows));
  }
  const int n = static_cast<int>(frames.size());
  min_free = std::clamp(min_free, 1, n);
  cv::Mat plate(first.size(), CV_8UC3);
  cv::Mat used_all(first.size(), CV_8UC1, cv::Scalar(0));
  ParallelFor(first.rows, [&](int64_t row) {
    const int y = static_cast<int>(row);
    std::vector<int> free_frames;
    std::vector<uint8_t> values;
    uint8_t* out = plate.ptr<uint8_t>(y);
    for (int x = 0; x < first.cols; ++x) {
      free_frames.clear();
      for (int i = 0; i < n; ++i)
        if (excluded[i].ptr<uint8_t>(y)[x] == 0) free_frames.push_back(i);
      if (static_cast<int>(free_frames.size()) < min_free) {
        free_frames.resize(n);
        for (int i = 0; i < n; ++i) free_frames[i] = i;
        used_all.ptr<uint8_t>(y)[x] = 255;
      }
      const int m = static_cast<int>(free_frames.size());
      values.resize(m);
      for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < m; ++i) values[i] = frames[free_frames[i]].ptr<uint8_t>(y)[3 * x + k];
        std::nth_element(values.begin(), values.begin() + (m - 1) / 2, values.end());
        out[3 * x + k] = values[(m - 1) / 2];
      }
    }
  });
  if (fallback != nullptr) *fallback = used_all;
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

std::optional<cv::Vec3b> BackgroundColour(const Database& db) {
  // Every 7th pixel of each view read, per channel.
  std::array<std::vector<uint8_t>, 3> values;
  const auto add = [&](const cv::Mat& image, const cv::Mat& mask) {
    for (int y = 0; y < image.rows; y += 7) {
      for (int x = 0; x < image.cols; x += 7) {
        if (!mask.empty() && mask.at<uint8_t>(y, x) != 0) continue;
        const cv::Vec3b p = image.at<cv::Vec3b>(y, x);
        for (int k = 0; k < 3; ++k) values[k].push_back(p[k]);
      }
    }
  };
  for (int c = 0; c < db.NumCameras(); ++c) {
    const cv::Mat plate = db.ReadPlate(c);
    if (!plate.empty()) add(plate, cv::Mat());
  }
  if (values[0].empty()) {
    // No plates: the images outside the masks, when the masks are a segmentation (not all 255).
    std::vector<std::pair<int, int>> frames;
    for (const SequenceInfo& s : db.Sequences())
      for (int f : db.CompletedFrames(s.id)) frames.emplace_back(s.id, f);
    for (int i : SpreadFrames(static_cast<int>(frames.size()), 4)) {
      for (int c = 0; c < db.NumCameras(); ++c) {
        const cv::Mat mask = db.ReadMask(frames[i].first, frames[i].second, c);
        if (cv::countNonZero(mask) > 0.9 * mask.total()) continue;
        add(db.ReadImage(frames[i].first, frames[i].second, c), mask);
      }
    }
  }
  if (values[0].empty()) return std::nullopt;
  cv::Vec3b colour;
  for (int k = 0; k < 3; ++k) {
    std::nth_element(values[k].begin(), values[k].begin() + values[k].size() / 2, values[k].end());
    colour[k] = values[k][values[k].size() / 2];
  }
  return colour;
}

bool IsImageFile(const fs::path& path) {
  const std::string ext = ToLower(path.extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

std::vector<cv::Mat> ReadPlateFolder(const fs::path& folder, const std::vector<Camera>& cameras) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder.string(), "", "plate folder does not exist");
  std::vector<cv::Mat> plates;
  for (const Camera& camera : cameras) {
    // <camera>/ with plate images, or <camera>.<ext>.
    const fs::path sub = folder / camera.name;
    std::vector<fs::path> files;
    if (fs::is_directory(sub, ec)) {
      for (const auto& entry : fs::directory_iterator(sub, ec))
        if (entry.is_regular_file() && IsImageFile(entry.path())) files.push_back(entry.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) throw InputError(sub.string(), fmt::format("camera '{}'", camera.name), "holds no plate images");
    } else {
      for (const auto& entry : fs::directory_iterator(folder, ec)) {
        if (entry.is_regular_file() && entry.path().stem() == camera.name && IsImageFile(entry.path()))
          files.push_back(entry.path());
      }
      std::sort(files.begin(), files.end());
      if (files.empty())
        throw InputError(folder.string(), fmt::format("camera '{}'", camera.name),
                         fmt::format("no plate: expected {}.png (or .jpg, ...) or a folder {}/", camera.name, camera.name));
      files.resize(1);
    }
    std::vector<cv::Mat> images;
    for (const fs::path& file : files) images.push_back(ReadPlateImage(file, camera));
    plates.push_back(MedianPlate(images));
  }
  return plates;
}

}  // namespace vbc
