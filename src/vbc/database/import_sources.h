// Private to the database stage: the frames of one camera of a capture being imported, from an
// image folder (files in name order) or a video (read sequentially). Used by capture_import.cc.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace vbc {

// One camera's frames, from an image folder or a video (read sequentially).
class FrameSource {
 public:
  // InputError naming the path when it is no image folder or readable video.
  FrameSource(std::string camera, std::filesystem::path path);
  const std::string& camera() const { return camera_; }
  const std::filesystem::path& path() const { return path_; }
  cv::Size size() const { return size_; }
  int count() const { return count_; }  // video: the container's frame count (may be inexact)
  double fps() const { return fps_; }
  bool is_video() const { return video_ != nullptr; }

  // Frame `index` (ascending calls only for videos); empty when the source has no such frame.
  cv::Mat Read(int index);

 private:
  std::string camera_;
  std::filesystem::path path_;
  std::vector<std::filesystem::path> files_;
  std::unique_ptr<cv::VideoCapture> video_;
  cv::Size size_;
  int count_ = 0;
  double fps_ = 0;
  int next_ = 0;
};

// The source of `camera`: its entry in `videos`, else images/<camera>/ or images/<camera>.mp4
// (.avi, .mov, .mkv). InputError naming the folder and the camera when there is none.
// images/<camera>/ or images/<camera>.mp4 (.avi, .mov, .mkv) when there is one.
std::optional<std::filesystem::path> CameraSourceIn(const std::filesystem::path& images, const std::string& camera);

std::filesystem::path FindSource(const std::map<std::string, std::filesystem::path>& videos,
                                 const std::filesystem::path& images, const std::string& camera);

}  // namespace vbc
