// Image files of a database folder: colour images per camera and frame, foreground masks.
//
// Layout (paths relative to the database folder; these strings are the catalog's file references):
//   images/<sequence>/<camera>/<frame:06d>.png   colour, PNG (lossless, the default)
//   images/<sequence>/<camera>/<frame:06d>.jpg   colour, JPEG (ImageStoreOptions::jpeg_quality)
//   videos/<sequence>/<camera>.mp4               colour, one H.264 video per camera and sequence;
//                                                video frame i is database frame i
//   masks/<sequence>/<camera>/<frame:06d>.png    foreground mask, 8-bit, always PNG (lossless)
//   plates/<camera>.png                          clean background plate (the empty set), colour,
//                                                PNG; optional (a studio's, or a user's)
// Colour images are 8-bit BGR (OpenCV order), masks 8-bit single channel (0 background, 255 actor).
//
// Files are written atomically (temporary file beside them, then rename). Videos are written to
// videos/<sequence>/.<camera>.tmp-partial.mp4 while the sequence is captured and renamed to their
// final name by FinishVideos() when the sequence is complete, so a final .mp4 is always whole.
// An interrupted capture leaves partial videos, which are deleted (RemoveTemporaryFiles, or
// DiscardVideos) and the incomplete sequence is re-rendered from its first frame on resume.
//
// H.264 needs even frame sizes: an odd width (height) is padded by replicating the last column
// (row) before encoding, and decoding crops back to the camera's size. Decoding is frame-accurate:
// reads continue the open decoder when the requested frame is the next one or a few frames ahead,
// and seek with CAP_PROP_POS_FRAMES otherwise; a small LRU cache keeps the last decoded frames.
//
// Reading is thread-safe. Writing PNG/JPEG images and masks is thread-safe (each call writes its own
// file); mp4 writing, FinishVideos and DiscardVideos are for one thread at a time.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "vbc/util/lru_cache.h"

namespace vbc {

enum class ImageFormat { kPng, kJpeg, kMp4 };
const char* ImageFormatName(ImageFormat format);  // "png", "jpeg", "mp4"
// Throws InputError listing the accepted names.
ImageFormat ImageFormatFromName(const std::string& name);

// Writes BGR frames (CV_8UC3, one size) as an H.264 mp4 atomically; odd sizes are cropped to even
// (H.264 needs them). InputError naming `path` when the encoder cannot be opened.
void WriteMp4Atomically(const std::filesystem::path& path, const std::vector<cv::Mat>& frames,
                        double fps);

struct ImageStoreOptions {
  // How colour images are stored; masks are always PNG.
  ImageFormat format = ImageFormat::kPng;
  // JPEG quality, 1..100.
  int jpeg_quality = 95;
  // PNG zlib compression level, 0 .. 9 (smallest), or kPngFast: OpenCV's speed-tuned encoding
  // (SUB filter, zlib level 1, RLE strategy). On a 640x480 studio image kPngFast takes 8.5 ms and
  // 398 kB, level 1 (adaptive filters) 20 ms and 459 kB, level 0 10 ms and 924 kB.
  static constexpr int kPngFast = -1;
  int png_compression = kPngFast;
  // mp4 only: decoded frames kept in the LRU cache, >= 1.
  int decode_cache_frames = 32;
  // mp4 only: video decoders kept open at once, >= 1.
  int max_open_videos = 8;
  // fsync every file before it is renamed into place (survives power loss; costs ~10 ms per file
  // on an ordinary disk). Without it files reach the disk through the page cache, which is all a
  // killed process (SIGKILL) needs. Not stored in the database: a choice of the writing process.
  bool durable = false;

  // Throws InputError naming the field, the value and the rule.
  void Check() const;
};

// Names of a sequence or camera must be usable as folder names: letters, digits, '_', '-', '.',
// not starting with '.'. Throws InputError naming `what` (e.g. "sequence") otherwise.
void CheckStorageName(const std::string& name, const std::string& what);

class ImageStore {
 public:
  ImageStore(std::filesystem::path root, ImageStoreOptions options);
  ~ImageStore();  // unfinished videos are closed and their partial files removed
  ImageStore(const ImageStore&) = delete;
  ImageStore& operator=(const ImageStore&) = delete;

  const ImageStoreOptions& options() const { return options_; }
  const std::filesystem::path& root() const { return root_; }

  // File references (relative paths) for a sequence, camera and frame.
  std::string ImageRef(const std::string& sequence, const std::string& camera, int frame) const;
  static std::string MaskRef(const std::string& sequence, const std::string& camera, int frame);
  static bool IsVideoRef(const std::string& ref);
  static std::string PlateRef(const std::string& camera);

  // Writes a colour image (CV_8UC3) and returns its reference. For mp4 the frame is appended to the
  // sequence's partial video: frames of a (sequence, camera) must come in order 0, 1, 2, ...
  // and all have one size; `fps` is the video's frame rate (used when it is opened).
  std::string WriteImage(const std::string& sequence, const std::string& camera, int frame,
                         double fps, const cv::Mat& image);
  // Writes a mask (CV_8UC1) as PNG and returns its reference.
  std::string WriteMask(const std::string& sequence, const std::string& camera, int frame,
                        const cv::Mat& mask);
  // Writes a camera's background plate (CV_8UC3) as PNG and returns its reference.
  std::string WritePlate(const std::string& camera, const cv::Mat& plate);
  // mp4: closes the videos of `sequence` and renames them to their final names; checks that each
  // holds `num_frames` frames. No-op for png/jpeg.
  void FinishVideos(const std::string& sequence, int num_frames);
  // mp4: closes and deletes the partial videos of `sequence`. No-op for png/jpeg.
  void DiscardVideos(const std::string& sequence);

  // Reads an image by reference; `frame` selects the video frame for mp4 references. When width
  // and height are > 0 the image must have that size. Missing or undecodable files (or frames past
  // the end of a video) throw InputError naming the file.
  cv::Mat ReadImage(const std::string& ref, int frame, int width = 0, int height = 0) const;
  cv::Mat ReadMask(const std::string& ref, int width = 0, int height = 0) const;
  // A camera's plate (CV_8UC3), or an empty Mat when the database has none for it. A plate that
  // exists but cannot be decoded or has another size than width x height throws InputError.
  cv::Mat ReadPlate(const std::string& camera, int width = 0, int height = 0) const;

  // Removes leftover temporary files (names starting with '.' and containing ".tmp") under
  // images/, masks/, plates/ and videos/; returns how many were removed. Call only when no other process
  // writes this folder.
  int RemoveTemporaryFiles() const;

 private:
  struct VideoOut;
  struct VideoIn;
  // A video frame, from the frame cache or decoded (DecodeVideoFrameNow).
  cv::Mat DecodeVideoFrame(const std::string& ref, int frame) const;
  cv::Mat DecodeVideoFrameNow(const std::string& ref, int frame) const;
  // Temporary file beside `ref`, then rename (fsync first when durable).
  void WriteFileAtomically(const std::string& ref, const std::vector<uchar>& bytes) const;

  std::filesystem::path root_;
  ImageStoreOptions options_;
  std::map<std::pair<std::string, std::string>, std::unique_ptr<VideoOut>> writers_;

  // Decoders (reading is const and thread-safe) and the LRU cache of decoded video frames, one
  // unit of its budget per frame.
  mutable std::mutex read_mutex_;
  mutable std::map<std::string, std::unique_ptr<VideoIn>> readers_;
  mutable int64_t read_clock_ = 0;
  std::unique_ptr<LruCache<std::pair<std::string, int>, cv::Mat>> frame_cache_;
};

}  // namespace vbc
