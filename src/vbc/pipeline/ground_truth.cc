#include "vbc/pipeline/ground_truth.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/raster/image_alpha.h"
#include "vbc/database/image_store.h"
#include "vbc/motion/resample.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/json_io.h"
#include "vbc/util/output_folder.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

nlohmann::json GroundTruthSummary::ToJson() const {
  return {{"frames", frames}, {"width", width}, {"height", height}, {"fps", fps},
          {"ms_per_frame", ms_per_frame}, {"camera_path_held", camera_path_held}};
}

namespace {

constexpr const char* kGroundTruthCommand = "vbc studio render";

void WritePng(const fs::path& path, const cv::Mat& image) {
  WriteFileAtomically(path, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), image)) {
      CheckCanWriteBeside(path);  // a full disk, not the encoder
      throw InputError(path.string(), "", "cannot write PNG");
    }
  });
}

}  // namespace

GroundTruthSummary RenderGroundTruth(const GroundTruthOptions& options, const Actor& actor,
                                     const Query& query, const fs::path& out_dir) {
  Timer timer;
  const QueryEvaluation eval = EvaluateQuery(query, actor, options.query_dir);
  if (eval.frames.empty()) throw InputError("query", "", "selects no frame");
  std::vector<int> frames;
  if (options.frames.empty()) {
    for (size_t i = 0; i < eval.frames.size(); ++i) frames.push_back(static_cast<int>(i));
  } else {
    frames = FrameIndices(ParseFrameRange(options.frames, "--frames"), static_cast<int>(eval.frames.size()), "query");
  }
  OutputFolderOptions folder;
  folder.command = kGroundTruthCommand;
  folder.subfolders = {"masks", "head_masks", "backdrop"};
  folder.overwrite = options.overwrite;
  PrepareOutputFolder(folder, out_dir);
  StudioOptions studio = options.studio;
  if (!options.sensor_noise) studio.noise_sigma = 0;
  const StudioRenderer renderer(studio, actor);
  StudioOptions empty_set = studio;
  empty_set.hide_actor = true;
  const StudioRenderer backdrop_renderer(empty_set, actor);
  if (options.write_backdrop) CreateFolder(out_dir / "backdrop");
  CameraResponse neutral;
  neutral.gain = Vec3f::Ones();
  neutral.offset = Vec3f::Zero();
  CreateFolder(out_dir / "masks");
  CreateFolder(out_dir / "head_masks");

  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress("ground truth", static_cast<int64_t>(frames.size()), progress_options);
  std::vector<cv::Mat> video_frames(options.write_video ? frames.size() : 0);
  ParallelFor(static_cast<int64_t>(frames.size()), [&](int64_t k) {
    const QueryFrame& f = eval.frames[frames[k]];
    StudioView view = renderer.Render(f.pose, f.camera, neutral, static_cast<uint64_t>(f.index) * 0x9E3779B97F4A7C15ull);
    const cv::Mat rgba = BgraWithAlpha(view.image, view.coverage);
    const std::string name = fmt::format("frame_{:06d}.png", f.index);
    WritePng(out_dir / name, rgba);
    WritePng(out_dir / "masks" / name, view.mask);
    WritePng(out_dir / "head_masks" / name, view.head_mask);
    if (options.write_backdrop) {
      const StudioView plate = backdrop_renderer.Render(f.pose, f.camera, neutral, 0);
      WritePng(out_dir / "backdrop" / name, plate.image);
    }
    if (options.write_video) video_frames[k] = view.image;
    progress.Advance();
  });
  progress.Finish();

  if (options.write_video) WriteMp4Atomically(out_dir / "video.mp4", video_frames, query.fps);

  GroundTruthSummary summary;
  summary.frames = static_cast<int>(frames.size());
  summary.width = query.width;
  summary.height = query.height;
  summary.fps = query.fps;
  summary.ms_per_frame = timer.ElapsedMs() / std::max<size_t>(1, frames.size());
  summary.camera_path_held = eval.camera_path_held;
  Json j = summary.ToJson();
  j[kWrittenByKey] = kGroundTruthCommand;
  j["query"] = query.ToJson();
  j["sensor_noise"] = options.sensor_noise;
  j["studio_seed"] = studio.seed;
  WriteJsonFile(out_dir / "summary.json", j);
  FinishOutputFolder(out_dir);
  return summary;
}

}  // namespace vbc
