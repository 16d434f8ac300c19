// Background plates: a camera's view of the empty set, for background subtraction. A studio
// shoots them (`vbc studio capture` stores one per camera, a user gives them with --background);
// without one, the temporal median of frames spread over the capture stands in: wherever the actor
// moves on, the median is the background (Piccardi 2004, "Background subtraction techniques: a
// review").
//
// As users keep them: a folder with one image per camera (<camera>.png, .jpg, .jpeg, .bmp, .tif,
// .tiff) or one folder per camera (<camera>/) holding a few plate images, whose per-pixel median is
// the plate (it removes a passer-by and most of the sensor noise).
#pragma once

#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

#include "vbc/camera/camera.h"

namespace vbc {

// Per-pixel, per-channel median of `frames` (all CV_8UC3 of one size, at least one). For an even
// count the lower of the two middle values. Throws InputError when the frames disagree in size or
// type.
cv::Mat MedianPlate(const std::vector<cv::Mat>& frames);

// The median of the background behind an actor who stays in place (balancing, talking): per
// pixel, the median of the frames where `excluded` (per frame, CV_8UC1 of the frames' size, 255 =
// a person's region, e.g. drawn from 2D keypoints) is 0 there. Where fewer than `min_free` frames
// are free, the median of all frames stands in, and `fallback` (may be null) is 255 there.
// InputError when the sizes or types disagree.
cv::Mat MedianPlateExcluding(const std::vector<cv::Mat>& frames, const std::vector<cv::Mat>& excluded, int min_free,
                             cv::Mat* fallback = nullptr);

// Up to `count` frame indices spread evenly over [0, num_frames), ascending, distinct.
std::vector<int> SpreadFrames(int num_frames, int count);

class Database;

// The colour of the database's background, for a synthesized video's backdrop when the user gives
// none (a novel camera has no plate): the per-channel median of its plates' pixels, else of its
// images' pixels outside the actor's masks (a few frame-views spread over the capture); nullopt
// when it has neither plates nor segmented masks.
std::optional<cv::Vec3b> BackgroundColour(const Database& database);

// Whether the extension is an image format vbc reads (case-insensitive).
bool IsImageFile(const std::filesystem::path& path);

// One plate per camera, in camera order (its image, or the median of its folder's), each CV_8UC3
// of the camera's size. InputError naming the file when a camera has no plate, a plate cannot be
// decoded, or its size is not the camera's.
std::vector<cv::Mat> ReadPlateFolder(const std::filesystem::path& folder, const std::vector<Camera>& cameras);

}  // namespace vbc
