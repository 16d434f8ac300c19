// The limits vbc enforces on what it reads (docs/formats.md, "Limits"). Each is checked where the
// value enters (a file's field, a flag) with an InputError that names the file, the field, the
// value and the allowed range, so that bad input ends in a clear message instead of an endless
// read, a deep recursion or an allocation that fails halfway through writing outputs.
#pragma once

#include <cstdint>
#include <string>

namespace vbc {

// Width and height of the images vbc renders or reads as a camera's size, pixels.
inline constexpr int kMaxImageSide = 16384;
// Frame rates of queries, motions (BVH "Frame Time") and resampling targets, frames per second.
inline constexpr double kMinFrameRate = 0.01;
inline constexpr double kMaxFrameRate = 1000;
// Frames of one motion (a BVH's "Frames:", a motion after resampling to a query's rate).
inline constexpr int kMaxMotionFrames = 1'000'000;
// Joint offsets and root positions of a motion, in the file's units (any component).
inline constexpr double kMaxMotionCoordinate = 1e6;
// Joints of one BVH hierarchy, and how deep its joint chain may nest (ROOT is depth 1).
inline constexpr int kMaxBvhJoints = 4096;
inline constexpr int kMaxBvhDepth = 256;
// Size of any one file vbc reads (JSON, BVH, glTF, YAML, XML, ...), bytes.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{2} << 30;  // 2 GiB
// OpenCV YAML (calibrations, camera/opencv_yaml.h): the size of one file, bytes; the values
// (scalars, list items, matrix entries) it may hold; and the entries of one !!opencv-matrix.
inline constexpr std::uintmax_t kMaxYamlFileBytes = std::uintmax_t{64} << 20;  // 64 MiB
inline constexpr int64_t kMaxYamlValues = 2'000'000;
inline constexpr int64_t kMaxYamlMatrixValues = 1'000'000;

// Throws InputError(source, field, ...) unless 1 <= width, height <= kMaxImageSide.
void CheckImageSize(const std::string& source, const std::string& field, int64_t width,
                    int64_t height);
// Throws InputError(source, field, ...) unless fps is in [kMinFrameRate, kMaxFrameRate].
void CheckFrameRate(const std::string& source, const std::string& field, double fps);

}  // namespace vbc
