#include "vbc/database/import_sources.h"

#include <algorithm>

#include <fmt/format.h>

#include <opencv2/imgcodecs.hpp>

#include "vbc/database/plate_files.h"
#include "vbc/util/exception.h"

namespace vbc {
namespace fs = std::filesystem;

FrameSource::FrameSource(std::string camera, fs::path path) : camera_(std::move(camera)), path_(std::move(path)) {
  if (fs::is_directory(path_)) {
    for (const auto& entry : fs::directory_iterator(path_))
      if (entry.is_regular_file() && IsImageFile(entry.path())) files_.push_back(entry.path());
    std::sort(files_.begin(), files_.end());
    if (files_.empty())
      throw InputError(path_.string(), fmt::format("camera '{}'", camera_), "no image files");
    cv::Mat first = cv::imread(files_[0].string(), cv::IMREAD_COLOR);
    if (first.empty())
      throw InputError(files_[0].string(), fmt::format("camera '{}'", camera_), "cannot decode image");
    size_ = first.size();
    count_ = static_cast<int>(files_.size());
  } else {
    video_ = std::make_unique<cv::VideoCapture>(path_.string());
    if (!video_->isOpened())
      throw InputError(path_.string(), fmt::format("camera '{}'", camera_), "cannot open video");
    size_ = cv::Size(static_cast<int>(video_->get(cv::CAP_PROP_FRAME_WIDTH)),
                     static_cast<int>(video_->get(cv::CAP_PROP_FRAME_HEIGHT)));
    count_ = static_cast<int>(video_->get(cv::CAP_PROP_FRAME_COUNT));
    fps_ = video_->get(cv::CAP_PROP_FPS);
  }
}

cv::Mat FrameSource::Read(int index) {
  cv::Mat image;
  if (!video_) {
    if (index < 0 || index >= count_) return image;
    image = cv::imread(files_[index].string(), cv::IMREAD_COLOR);
    if (image.empty())
      throw InputError(files_[index].string(), fmt::format("camera '{}'", camera_),
                       "cannot decode image");
    return image;
  }
  while (next_ < index) {
    if (!video_->grab()) return image;
    ++next_;
  }
  if (!video_->read(image)) return cv::Mat();
  ++next_;
  return image;
}

std::optional<fs::path> CameraSourceIn(const fs::path& images, const std::string& camera) {
  const fs::path folder = images / camera;
  if (fs::is_directory(folder)) return folder;
  for (const char* ext : {".mp4", ".avi", ".mov", ".mkv", ".MP4"}) {
    const fs::path video = images / (camera + ext);
    if (fs::is_regular_file(video)) return video;
  }
  return std::nullopt;
}

fs::path FindSource(const std::map<std::string, fs::path>& videos, const fs::path& images, const std::string& camera) {
  if (auto it = videos.find(camera); it != videos.end()) return it->second;
  if (images.empty())
    throw InputError("import", fmt::format("camera '{}'", camera),
                     "no source: neither an images folder nor a video for it");
  if (std::optional<fs::path> source = CameraSourceIn(images, camera)) return *source;
  throw InputError(images.string(), fmt::format("camera '{}'", camera),
                   fmt::format("no image folder '{}/' or video '{}.mp4' for the camera", camera,
                               camera));
}

std::vector<std::string> FindTakes(const fs::path& images, const std::vector<std::string>& cameras) {
  std::vector<std::string> takes;
  const auto has_any = [&](const fs::path& folder) {
    return std::any_of(cameras.begin(), cameras.end(), [&](const std::string& c) { return CameraSourceIn(folder, c).has_value(); });
  };
  std::error_code ec;
  if (!fs::is_directory(images, ec) || has_any(images)) return takes;
  for (const auto& entry : fs::directory_iterator(images, ec)) {
    if (entry.is_directory() && has_any(entry.path())) takes.push_back(entry.path().filename().string());
  }
  std::sort(takes.begin(), takes.end());
  return takes;
}

}  // namespace vbc
