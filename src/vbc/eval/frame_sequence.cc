#include "vbc/eval/frame_sequence.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>

#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"
#include "vbc/util/strings.h"

namespace vbc {
namespace fs = std::filesystem;
namespace {

// Sorted *.png files (extension case-insensitive) directly in `folder`, hidden ones (a name that
// starts with '.', such as the temporary files of a killed writer) left out.
std::vector<fs::path> ListPngs(const fs::path& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && name[0] != '.' && ToLower(entry.path().extension().string()) == ".png") {
      files.push_back(entry.path());
    }
  }
  if (ec) throw InputError(folder.string(), "", "cannot list folder: " + ec.message());
  std::sort(files.begin(), files.end());
  return files;
}

cv::Mat Decode(const fs::path& file) {
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw InputError(file.string(), "", "cannot decode image (not a valid PNG?)");
  if (image.depth() == CV_16U) image.convertTo(image, CV_8U, 1.0 / 257.0);
  if (image.depth() != CV_8U) {
    throw InputError(file.string(), "", "unsupported pixel depth (expected 8- or 16-bit)");
  }
  return image;
}

void CheckSize(const FrameSequence& sequence, const fs::path& file, const cv::Mat& image) {
  if (image.size() != sequence.size) {
    throw InputError(file.string(), "",
                     fmt::format("image is {}x{}, the sequence's first frame {} is {}x{}",
                                 image.cols, image.rows, sequence.frame_files.front().string(),
                                 sequence.size.width, sequence.size.height));
  }
}

// A mask file as 0 / 255: grey > 127 (an RGBA mask: its alpha).
cv::Mat LoadMask(const FrameSequence& sequence, const fs::path& file) {
  cv::Mat mask = Decode(file);
  CheckSize(sequence, file, mask);
  if (mask.channels() == 4) cv::extractChannel(mask, mask, 3);
  if (mask.channels() == 3) cv::cvtColor(mask, mask, cv::COLOR_BGR2GRAY);
  return mask > 127;
}

}  // namespace

FrameSequence OpenFrameSequence(const fs::path& folder) {
  if (!fs::exists(folder)) throw InputError(folder.string(), "", "folder does not exist");
  if (!fs::is_directory(folder)) throw InputError(folder.string(), "", "not a folder of frames");
  FrameSequence sequence;
  sequence.folder = folder;
  sequence.frame_files = ListPngs(folder);
  if (sequence.frame_files.empty()) {
    throw InputError(folder.string(), "", "no frames (expected *.png files, e.g. frame_000000.png)");
  }
  CheckCompleteResult(folder, sequence.num_frames());
  for (const auto& [name, files] : {std::pair{"masks", &sequence.mask_files},
                                     std::pair{"head_masks", &sequence.head_mask_files}}) {
    const fs::path masks = folder / name;
    if (!fs::is_directory(masks)) continue;
    *files = ListPngs(masks);
    if (files->size() != sequence.frame_files.size()) {
      throw InputError(masks.string(), "",
                       fmt::format("{} masks for {} frames in {}", files->size(),
                                   sequence.frame_files.size(), folder.string()));
    }
  }
  sequence.size = Decode(sequence.frame_files.front()).size();
  return sequence;
}

EvalFrame LoadFrame(const FrameSequence& sequence, int index) {
  VBC_CHECK(index >= 0 && index < sequence.num_frames());
  const fs::path& file = sequence.frame_files[index];
  const cv::Mat image = Decode(file);
  CheckSize(sequence, file, image);
  EvalFrame frame;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, frame.bgr, cv::COLOR_GRAY2BGR); break;
    case 3: frame.bgr = image; break;
    case 4: cv::cvtColor(image, frame.bgr, cv::COLOR_BGRA2BGR); break;
    default:
      throw InputError(file.string(), "",
                       fmt::format("{} channels (expected grey, RGB or RGBA)", image.channels()));
  }
  // Mask: masks/ file, else alpha, else the whole image.
  if (!sequence.mask_files.empty()) {
    frame.mask = LoadMask(sequence, sequence.mask_files[index]);
  } else if (image.channels() == 4) {
    cv::Mat alpha;
    cv::extractChannel(image, alpha, 3);
    frame.mask = alpha > 127;
  } else {
    frame.mask = cv::Mat(image.size(), CV_8UC1, cv::Scalar(255));
  }
  if (!sequence.head_mask_files.empty()) frame.head_mask = LoadMask(sequence, sequence.head_mask_files[index]);
  return frame;
}

void CheckSequencesMatch(const FrameSequence& result, const FrameSequence& truth) {
  if (result.num_frames() != truth.num_frames()) {
    VBC_THROW_INPUT("result {} has {} frames but truth {} has {}", result.folder.string(),
                    result.num_frames(), truth.folder.string(), truth.num_frames());
  }
  if (result.size != truth.size) {
    VBC_THROW_INPUT("result {} has {}x{} frames but truth {} has {}x{}", result.folder.string(),
                    result.size.width, result.size.height, truth.folder.string(),
                    truth.size.width, truth.size.height);
  }
}

}  // namespace vbc
