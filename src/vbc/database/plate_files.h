// Background plates as users keep them: a folder with one image per camera (<camera>.png, .jpg,
// .jpeg, .bmp, .tif, .tiff) or one folder per camera (<camera>/) holding a few plate images, whose
// per-pixel median is the plate (segmentation/background_plate.h: it removes a passer-by and
// most of the sensor noise).
#pragma once

#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/camera/camera.h"

namespace vbc {

// Whether the extension is an image format vbc reads (case-insensitive).
bool IsImageFile(const std::filesystem::path& path);

// The plate images of each camera, in camera order (one, or a folder's), each CV_8UC3 of the
// camera's size. InputError naming the file when a camera has no plate, a plate cannot be
// decoded, or its size is not the camera's.
std::vector<std::vector<cv::Mat>> ReadPlateFolder(const std::filesystem::path& folder, const std::vector<Camera>& cameras);

}  // namespace vbc
