#include "vbc/database/plate_files.h"

#include <algorithm>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "vbc/util/exception.h"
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

}  // namespace

bool IsImageFile(const fs::path& path) {
  const std::string ext = ToLower(path.extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

std::vector<std::vector<cv::Mat>> ReadPlateFolder(const fs::path& folder, const std::vector<Camera>& cameras) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw InputError(folder.string(), "", "plate folder does not exist");
  std::vector<std::vector<cv::Mat>> plates;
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
    plates.push_back(std::move(images));
  }
  return plates;
}

}  // namespace vbc
