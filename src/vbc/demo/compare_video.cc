#include "vbc/demo/compare_video.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "vbc/database/image_store.h"
#include "vbc/eval/frame_sequence.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/output_folder.h"
#include "vbc/util/progress.h"

namespace vbc {

namespace fs = std::filesystem;

void CompareVideoOptions::Check() const {
  if (!(tile_scale > 0 && tile_scale <= 1)) VBC_THROW_INPUT("compare video: tile_scale {} must be in (0, 1]", tile_scale);
  if (label_height < 12) VBC_THROW_INPUT("compare video: label_height {} must be >= 12", label_height);
  if (!(fps > 0) || !std::isfinite(fps)) VBC_THROW_INPUT("compare video: fps {} must be > 0", fps);
}

cv::Mat CompareFrame(const CompareVideoOptions& options, const std::vector<std::string>& labels,
                     const std::vector<cv::Mat>& frames_bgr) {
  VBC_CHECK_EQ(labels.size(), frames_bgr.size());
  VBC_CHECK(!frames_bgr.empty());
  const cv::Rect whole(cv::Point(0, 0), frames_bgr.front().size());
  const cv::Rect region = options.crop.empty() ? whole : options.crop;
  VBC_CHECK((region & whole) == region);
  const cv::Size frame = region.size();
  const int tw = std::max(2, static_cast<int>(std::lround(frame.width * options.tile_scale)));
  const int th = std::max(2, static_cast<int>(std::lround(frame.height * options.tile_scale)));
  const int n = static_cast<int>(frames_bgr.size());
  cv::Mat out(options.label_height + th, n * tw, CV_8UC3, cv::Scalar(32, 32, 32));
  const double font_scale = options.label_height / 40.0;
  for (int i = 0; i < n; ++i) {
    VBC_CHECK(frames_bgr[i].size() == whole.size());
    cv::Mat tile;
    cv::resize(frames_bgr[i](region), tile, cv::Size(tw, th), 0, 0, cv::INTER_AREA);
    tile.copyTo(out(cv::Rect(i * tw, options.label_height, tw, th)));
    int baseline = 0;
    const cv::Size text = cv::getTextSize(labels[i], cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline);
    const cv::Point origin(i * tw + (tw - text.width) / 2, (options.label_height + text.height) / 2);
    cv::putText(out, labels[i], origin, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(240, 240, 240), 1, cv::LINE_AA);
    if (i > 0) cv::line(out, cv::Point(i * tw, 0), cv::Point(i * tw, out.rows - 1), cv::Scalar(0, 0, 0), 1);
  }
  return out;
}

namespace {

// Opens every folder and checks that they match; the labels in order.
std::vector<FrameSequence> OpenAll(const std::vector<std::pair<std::string, fs::path>>& sequences,
                                   const fs::path& output, std::vector<std::string>* labels) {
  if (sequences.empty()) VBC_THROW_INPUT("compare {}: no sequence to show", output.string());
  std::vector<fs::path> folders;
  for (const auto& [label, folder] : sequences) folders.push_back(folder);
  CheckOutsideInputs(output.has_parent_path() ? output.parent_path() : fs::path("."), folders);
  std::vector<FrameSequence> opened;
  for (const auto& [label, folder] : sequences) {
    if (label.empty()) VBC_THROW_INPUT("compare: empty label for {}", folder.string());
    labels->push_back(label);
    opened.push_back(OpenFrameSequence(folder));
    if (opened.size() > 1) CheckSequencesMatch(opened.back(), opened.front());
  }
  return opened;
}

void CheckCrop(const CompareVideoOptions& options, const FrameSequence& sequence) {
  const cv::Rect whole(cv::Point(0, 0), sequence.size);
  if (!options.crop.empty() && (options.crop & whole) != options.crop)
    VBC_THROW_INPUT("compare: the crop {}x{}+{}+{} is not inside the {}x{} frames of {}", options.crop.width,
                    options.crop.height, options.crop.x, options.crop.y, sequence.size.width, sequence.size.height,
                    sequence.folder.string());
}

}  // namespace

void WriteCompareImage(const CompareVideoOptions& options, const std::vector<std::pair<std::string, fs::path>>& sequences,
                       int frame, const fs::path& output) {
  options.Check();
  std::vector<std::string> labels;
  const std::vector<FrameSequence> opened = OpenAll(sequences, output, &labels);
  CheckCrop(options, opened.front());
  if (frame < 0 || frame >= opened.front().num_frames())
    VBC_THROW_INPUT("compare: frame {} is outside the {} frames of {}", frame, opened.front().num_frames(),
                    opened.front().folder.string());
  std::vector<cv::Mat> tiles;
  for (const FrameSequence& s : opened) tiles.push_back(LoadFrame(s, frame).bgr);
  const cv::Mat image = CompareFrame(options, labels, tiles);
  WriteFileAtomically(output, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) throw InputError(output.string(), "", "cannot write the image (extension?)");
  });
}

int WriteCompareVideo(const CompareVideoOptions& options,
                      const std::vector<std::pair<std::string, fs::path>>& sequences, const fs::path& output) {
  options.Check();
  std::vector<std::string> labels;
  const std::vector<FrameSequence> opened = OpenAll(sequences, output, &labels);
  CheckCrop(options, opened.front());
  const int frames = opened.front().num_frames();
  std::vector<cv::Mat> video(frames);
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("compare video", frames, progress_options);
  for (int t = 0; t < frames; ++t) {
    std::vector<cv::Mat> tiles;
    for (const FrameSequence& s : opened) tiles.push_back(LoadFrame(s, t).bgr);
    video[t] = CompareFrame(options, labels, tiles);
    progress.Advance();
  }
  progress.Finish();
  WriteMp4Atomically(output, video, options.fps);
  return frames;
}

}  // namespace vbc
