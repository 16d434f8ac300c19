#include "vbc/database/image_store.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <system_error>

#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

// Frames ahead of the decoder's position that are decoded forward instead of seeking.
constexpr int kMaxForwardDecode = 48;

// OpenCV applies its speed-tuned PNG settings (SUB filter, zlib level 1, RLE) only when no
// compression level is given; an explicit level selects libpng's adaptive filtering.
std::vector<int> PngParams(int compression) {
  if (compression == ImageStoreOptions::kPngFast) return {};
  return {cv::IMWRITE_PNG_COMPRESSION, compression};
}

std::string FrameFileName(int frame, const char* extension) {
  return fmt::format("{:06d}.{}", frame, extension);
}

fs::path PartialVideoPath(const fs::path& root, const std::string& sequence,
                          const std::string& camera) {
  return root / "videos" / sequence / ("." + camera + ".tmp-partial.mp4");
}

// Pads an odd-sized image to even size by replicating the last column / row.
cv::Mat PadToEven(const cv::Mat& image) {
  const int pad_right = image.cols % 2, pad_bottom = image.rows % 2;
  if (pad_right == 0 && pad_bottom == 0) return image;
  cv::Mat padded;
  cv::copyMakeBorder(image, padded, 0, pad_bottom, 0, pad_right, cv::BORDER_REPLICATE);
  return padded;
}

void CheckSize(const cv::Mat& image, int width, int height, const std::string& file) {
  if (width > 0 && height > 0 && (image.cols != width || image.rows != height)) {
    throw InputError(file, "",
                     fmt::format("image is {}x{}, the camera's size is {}x{}", image.cols,
                                 image.rows, width, height));
  }
}

}  // namespace

// ---- Names and options -------------------------------------------------------------------------

const char* ImageFormatName(ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng: return "png";
    case ImageFormat::kJpeg: return "jpeg";
    case ImageFormat::kMp4: return "mp4";
  }
  return "?";
}

ImageFormat ImageFormatFromName(const std::string& name) {
  for (ImageFormat f : {ImageFormat::kPng, ImageFormat::kJpeg, ImageFormat::kMp4}) {
    if (name == ImageFormatName(f)) return f;
  }
  if (name == "jpg") return ImageFormat::kJpeg;
  throw InputError(fmt::format("unknown image format '{}'; accepted: png, jpeg, mp4", name));
}

void ImageStoreOptions::Check() const {
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw InputError(fmt::format("jpeg_quality = {}: must be in 1..100", jpeg_quality));
  if (png_compression != kPngFast && (png_compression < 0 || png_compression > 9))
    throw InputError(
        fmt::format("png_compression = {}: must be in 0..9 or {} (fast)", png_compression, kPngFast));
  if (decode_cache_frames < 1)
    throw InputError(fmt::format("decode_cache_frames = {}: must be >= 1", decode_cache_frames));
  if (max_open_videos < 1)
    throw InputError(fmt::format("max_open_videos = {}: must be >= 1", max_open_videos));
}

void CheckStorageName(const std::string& name, const std::string& what) {
  bool ok = !name.empty() && name[0] != '.' && name.size() <= 200;
  for (char c : name) {
    ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  }
  if (!ok) {
    throw InputError(fmt::format(
        "{} name '{}' cannot be a folder name: use letters, digits, '_', '-' and '.' (not first)",
        what, name));
  }
}

// ---- ImageStore --------------------------------------------------------------------------------

struct ImageStore::VideoOut {
  cv::VideoWriter writer;
  fs::path partial_path;
  fs::path final_path;
  int next_frame = 0;
  int width = 0, height = 0;  // unpadded
};

struct ImageStore::VideoIn {
  cv::VideoCapture capture;
  int next_frame = 0;  // frame the next read() returns
  int num_frames = 0;
  int64_t last_used = 0;
};

ImageStore::ImageStore(fs::path root, ImageStoreOptions options)
    : root_(std::move(root)), options_(options) {
  options_.Check();
  frame_cache_ = std::make_unique<LruCache<std::pair<std::string, int>, cv::Mat>>(options_.decode_cache_frames);
}

ImageStore::~ImageStore() {
  for (auto& [key, out] : writers_) {
    out->writer.release();
    std::error_code ignored;
    fs::remove(out->partial_path, ignored);
  }
}

std::string ImageStore::ImageRef(const std::string& sequence, const std::string& camera,
                                 int frame) const {
  switch (options_.format) {
    case ImageFormat::kPng:
      return fmt::format("images/{}/{}/{}", sequence, camera, FrameFileName(frame, "png"));
    case ImageFormat::kJpeg:
      return fmt::format("images/{}/{}/{}", sequence, camera, FrameFileName(frame, "jpg"));
    case ImageFormat::kMp4: return fmt::format("videos/{}/{}.mp4", sequence, camera);
  }
  return "";
}

std::string ImageStore::MaskRef(const std::string& sequence, const std::string& camera,
                                int frame) {
  return fmt::format("masks/{}/{}/{}", sequence, camera, FrameFileName(frame, "png"));
}

std::string ImageStore::PlateRef(const std::string& camera) {
  return fmt::format("plates/{}.png", camera);
}

bool ImageStore::IsVideoRef(const std::string& ref) {
  return ref.size() > 4 && ref.compare(ref.size() - 4, 4, ".mp4") == 0;
}

std::string ImageStore::WriteImage(const std::string& sequence, const std::string& camera,
                                   int frame, double fps, const cv::Mat& image) {
  VBC_CHECK(image.type() == CV_8UC3 && !image.empty());
  const std::string ref = ImageRef(sequence, camera, frame);
  if (options_.format != ImageFormat::kMp4) {
    std::vector<uchar> bytes;
    std::vector<int> params;
    const char* ext = ".png";
    if (options_.format == ImageFormat::kJpeg) {
      ext = ".jpg";
      params = {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality};
    } else {
      params = PngParams(options_.png_compression);
    }
    if (!cv::imencode(ext, image, bytes, params))
      throw InputError(ref, "", "OpenCV cannot encode the image");
    WriteFileAtomically(ref, bytes);
    return ref;
  }

  // mp4: append to the sequence's partial video.
  auto& out = writers_[{sequence, camera}];
  if (!out) {
    VBC_CHECK_EQ(frame, 0);  // a video starts at frame 0 (resume re-renders the sequence)
    if (!(fps > 0)) throw InputError(ref, "", fmt::format("frame rate {} must be > 0", fps));
    out = std::make_unique<VideoOut>();
    out->partial_path = PartialVideoPath(root_, sequence, camera);
    out->final_path = root_ / ref;
    out->width = image.cols;
    out->height = image.rows;
    fs::create_directories(out->partial_path.parent_path());
    const cv::Size size(image.cols + image.cols % 2, image.rows + image.rows % 2);
    out->writer.open(out->partial_path.string(), cv::CAP_FFMPEG,
                     cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps, size, true);
    if (!out->writer.isOpened()) {
      writers_.erase({sequence, camera});
      CheckCanWriteBeside(out->partial_path);  // a full disk, not the codec
      throw InputError(ref, "", "OpenCV cannot open an H.264 ('avc1') video writer");
    }
  }
  VBC_CHECK_EQ(frame, out->next_frame);
  VBC_CHECK(image.cols == out->width && image.rows == out->height);
  out->writer.write(PadToEven(image));
  ++out->next_frame;
  return ref;
}

std::string ImageStore::WriteMask(const std::string& sequence, const std::string& camera,
                                  int frame, const cv::Mat& mask) {
  VBC_CHECK(mask.type() == CV_8UC1 && !mask.empty());
  const std::string ref = MaskRef(sequence, camera, frame);
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", mask, bytes, PngParams(options_.png_compression)))
    throw InputError(ref, "", "OpenCV cannot encode the mask");
  WriteFileAtomically(ref, bytes);
  return ref;
}

std::string ImageStore::WritePlate(const std::string& camera, const cv::Mat& plate) {
  VBC_CHECK(plate.type() == CV_8UC3 && !plate.empty());
  const std::string ref = PlateRef(camera);
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", plate, bytes, PngParams(options_.png_compression)))
    throw InputError(ref, "", "OpenCV cannot encode the plate");
  WriteFileAtomically(ref, bytes);
  return ref;
}

void ImageStore::FinishVideos(const std::string& sequence, int num_frames) {
  for (auto it = writers_.begin(); it != writers_.end();) {
    if (it->first.first != sequence) {
      ++it;
      continue;
    }
    VideoOut& out = *it->second;
    out.writer.release();
    CheckCanWriteBeside(out.partial_path);  // OpenCV's writer does not report a full disk
    if (out.next_frame != num_frames) {
      throw LogicError(fmt::format("{}: {} frames written, the sequence has {}",
                                   out.final_path.string(), out.next_frame, num_frames));
    }
    std::error_code ec;
    fs::rename(out.partial_path, out.final_path, ec);
    if (ec) throw InputError(out.final_path.string(), "", "cannot rename video: " + ec.message());
    it = writers_.erase(it);
  }
}

void ImageStore::DiscardVideos(const std::string& sequence) {
  for (auto it = writers_.begin(); it != writers_.end();) {
    if (it->first.first != sequence) {
      ++it;
      continue;
    }
    it->second->writer.release();
    std::error_code ignored;
    fs::remove(it->second->partial_path, ignored);
    it = writers_.erase(it);
  }
  // Partial videos of an earlier, interrupted process.
  std::error_code ec;
  const fs::path folder = root_ / "videos" / sequence;
  if (fs::is_directory(folder, ec)) {
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(".") && name.find(".tmp") != std::string::npos) {
        fs::remove(entry.path(), ec);
      }
    }
  }
}

void ImageStore::WriteFileAtomically(const std::string& ref,
                                     const std::vector<uchar>& bytes) const {
  static std::atomic<int> counter{0};
  const fs::path path = root_ / ref;
  CreateFolder(path.parent_path());
  std::error_code ec;
  // The temporary name starts with '.' and holds ".tmp" (RemoveTemporaryFiles finds it).
  const fs::path tmp = path.parent_path() / fmt::format(".{}.tmp{}-{}{}", path.stem().string(),
                                                        ::getpid(), counter.fetch_add(1),
                                                        path.extension().string());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw InputError(tmp.string(), "", std::string("cannot open for writing: ") + std::strerror(errno));
  try {
    WriteAllToFd(fd, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path);
  } catch (...) {
    ::close(fd);
    fs::remove(tmp, ec);
    throw;
  }
  if (options_.durable) ::fsync(fd);
  ::close(fd);
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw InputError(path.string(), "", "cannot rename temporary file: " + ec.message());
  }
}

cv::Mat ImageStore::ReadImage(const std::string& ref, int frame, int width, int height) const {
  const fs::path path = root_ / ref;
  if (IsVideoRef(ref)) {
    cv::Mat image = DecodeVideoFrame(ref, frame);
    // Crop the even-size padding back to the camera's size.
    if (width > 0 && height > 0) {
      if (image.cols < width || image.rows < height || image.cols > width + 1 ||
          image.rows > height + 1) {
        CheckSize(image, width, height, path.string());
      }
      image = image(cv::Rect(0, 0, width, height)).clone();
    }
    return image;
  }
  if (!fs::exists(path)) throw InputError(path.string(), "", "image file is missing");
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (image.empty()) throw InputError(path.string(), "", "cannot be decoded as an image");
  CheckSize(image, width, height, path.string());
  return image;
}

cv::Mat ImageStore::ReadMask(const std::string& ref, int width, int height) const {
  const fs::path path = root_ / ref;
  if (!fs::exists(path)) throw InputError(path.string(), "", "mask file is missing");
  cv::Mat mask = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (mask.empty()) throw InputError(path.string(), "", "cannot be decoded as an image");
  if (mask.type() != CV_8UC1) {
    throw InputError(path.string(), "",
                     fmt::format("mask must be 8-bit single channel, got {} channels of depth {}",
                                 mask.channels(), mask.depth()));
  }
  CheckSize(mask, width, height, path.string());
  return mask;
}

cv::Mat ImageStore::ReadPlate(const std::string& camera, int width, int height) const {
  const fs::path path = root_ / PlateRef(camera);
  std::error_code ec;
  if (!fs::exists(path, ec)) return cv::Mat();
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string(), "", "plate is not a regular file");
  cv::Mat plate = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (plate.empty()) throw InputError(path.string(), "", "cannot be decoded as an image");
  CheckSize(plate, width, height, path.string());
  return plate;
}

cv::Mat ImageStore::DecodeVideoFrame(const std::string& ref, int frame) const {
  return frame_cache_->GetOrMake({ref, frame}, [&] { return DecodeVideoFrameNow(ref, frame); },
                                 [](const cv::Mat&) { return size_t{1}; })->clone();
}

cv::Mat ImageStore::DecodeVideoFrameNow(const std::string& ref, int frame) const {
  std::lock_guard<std::mutex> lock(read_mutex_);
  const std::string file = (root_ / ref).string();

  // Open (or reuse) the decoder; close the least recently used one beyond max_open_videos.
  auto& in = readers_[ref];
  if (!in) {
    if (!fs::exists(file)) {
      readers_.erase(ref);
      throw InputError(file, "", "video file is missing");
    }
    in = std::make_unique<VideoIn>();
    if (!in->capture.open(file, cv::CAP_FFMPEG) || !in->capture.isOpened()) {
      readers_.erase(ref);
      throw InputError(file, "", "cannot be decoded as a video");
    }
    in->num_frames = static_cast<int>(in->capture.get(cv::CAP_PROP_FRAME_COUNT));
    while (static_cast<int>(readers_.size()) > options_.max_open_videos) {
      auto oldest = readers_.end();
      for (auto it = readers_.begin(); it != readers_.end(); ++it) {
        if (it->first != ref && (oldest == readers_.end() ||
                                 it->second->last_used < oldest->second->last_used)) {
          oldest = it;
        }
      }
      if (oldest == readers_.end()) break;
      readers_.erase(oldest);
    }
  }
  VideoIn& video = *readers_.at(ref);
  video.last_used = ++read_clock_;
  if (frame < 0 || (video.num_frames > 0 && frame >= video.num_frames)) {
    throw InputError(file, fmt::format("frame {}", frame),
                     fmt::format("the video has {} frames", video.num_frames));
  }

  // Decode forward from the current position when close; seek otherwise.
  if (frame < video.next_frame || frame > video.next_frame + kMaxForwardDecode) {
    video.capture.set(cv::CAP_PROP_POS_FRAMES, frame);
    video.next_frame = frame;
  }
  cv::Mat image;
  while (video.next_frame <= frame) {
    const bool ok = video.next_frame < frame ? video.capture.grab() : video.capture.read(image);
    if (!ok) {
      video.next_frame = 1 << 30;  // force a seek next time
      throw InputError(file, fmt::format("frame {}", frame), "cannot decode the frame");
    }
    ++video.next_frame;
  }
  if (image.empty()) throw InputError(file, fmt::format("frame {}", frame), "empty frame");
  return image;
}

int ImageStore::RemoveTemporaryFiles() const {
  int removed = 0;
  std::vector<fs::path> temporary;  // collected first: no removal while iterating
  for (const char* top : {"images", "masks", "plates", "videos"}) {
    std::error_code ec;
    const fs::path folder = root_ / top;
    if (!fs::is_directory(folder, ec)) continue;
    for (auto it = fs::recursive_directory_iterator(folder, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (it->is_regular_file(ec) && name.starts_with(".") &&
          name.find(".tmp") != std::string::npos) {
        temporary.push_back(it->path());
      }
    }
  }
  for (const fs::path& path : temporary) {
    std::error_code ec;
    if (fs::remove(path, ec)) ++removed;
  }
  if (removed > 0) VBC_LOG_INFO("{}: removed {} temporary files", root_.string(), removed);
  return removed;
}

void WriteMp4Atomically(const std::filesystem::path& path, const std::vector<cv::Mat>& frames,
                        double fps) {
  if (frames.empty()) return;
  const int w = frames.front().cols & ~1, h = frames.front().rows & ~1;
  WriteFileAtomically(path, [&](const std::filesystem::path& tmp) {
    cv::VideoWriter writer(tmp.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps,
                           cv::Size(w, h), true);
    if (!writer.isOpened()) {
      CheckCanWriteBeside(path);  // a full disk, not the codec
      throw InputError(path.string(), "", "cannot open an H.264 (avc1) video writer");
    }
    for (const cv::Mat& m : frames) writer.write(m(cv::Rect(0, 0, w, h)));
    writer.release();
    // OpenCV's writer does not say when a write failed: a full disk shows in a probe after it.
    CheckCanWriteBeside(path);
  });
}

}  // namespace vbc
