#include "vbc/synthesis/synth_command.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/database/image_store.h"
#include "vbc/synthesis/synth_setup.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/output_folder.h"
#include "vbc/util/parallel.h"
#include "vbc/util/progress.h"
#include "vbc/util/timer.h"

namespace vbc {
namespace fs = std::filesystem;

namespace {

void WriteEncoded(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", image, bytes)) throw InputError(path.string(), "", "cannot encode PNG");
  WriteBytesAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// The colour fits of all frames (filling cameras and head, `--no-color-adjust`: none) in brief:
// how many were fitted, and the medians of their overlap RMS before and after the transform.
Json SummarizeColorFits(const std::vector<FrameSynthStats>& stats) {
  std::vector<double> before, after, pixels;
  int64_t skipped = 0;
  for (const FrameSynthStats& s : stats) {
    for (const Json& fit : s.color_fits) {
      if (!fit.value("fitted", false)) {
        ++skipped;
        continue;
      }
      before.push_back(fit.at("rms_before").get<double>());
      after.push_back(fit.at("rms_after").get<double>());
      pixels.push_back(fit.at("num_pixels").get<double>());
    }
  }
  auto median = [](std::vector<double> v) -> Json {
    if (v.empty()) return nullptr;
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  return {{"fitted", before.size()},
          {"not_fitted", skipped},
          {"median_overlap_pixels", median(pixels)},
          {"median_rms_before", median(before)},
          {"median_rms_after", median(after)}};
}

constexpr const char* kSynthCommand = "vbc synth";

// What synthesis into options.output reads, and who owns that folder (util/output_folder.h).
OutputFolderOptions SynthOutputFolder(const SynthCommandOptions& options, const fs::path& db_folder) {
  OutputFolderOptions folder;
  folder.command = kSynthCommand;
  folder.subfolders = {"debug"};
  folder.inputs = {db_folder};
  if (!options.background.empty() && options.background[0] != '#' && fs::is_directory(options.background))
    folder.inputs.push_back(options.background);
  folder.overwrite = options.overwrite;
  return folder;
}

SynthSetupOptions SetupOptions(const SynthCommandOptions& options) {
  SynthSetupOptions setup;
  setup.database = options.database;
  setup.actor = options.actor;
  setup.background = options.background;
  setup.synth = options.synth;
  setup.shadow_light_given = options.shadow_light_given;
  setup.background_color_given = options.background_color_given;
  return setup;
}

}  // namespace

void CheckSynthOutput(const SynthCommandOptions& options, const fs::path& db_folder) {
  CheckOutputFolder(SynthOutputFolder(options, db_folder), options.output);
}

Json RunSynth(const SynthCommandOptions& options) {
  options.synth.Check();
  ThreadLimit limit(options.threads);
  Timer total;
  const SynthPlan plan = ReadSynthPlan(options.plan, options.database);
  const fs::path& db_folder = plan.db_folder;
  const OutputFolderOptions output_folder = SynthOutputFolder(options, db_folder);
  CheckOutputFolder(output_folder, options.output);
  SynthSetupOptions setup_options = SetupOptions(options);
  // The lighting cache: beside the plan, or in the database when asked (--cache-lighting).
  setup_options.synth.relight.cache_file =
      options.cache_lighting ? db_folder / "lighting.json" : fs::absolute(options.plan).parent_path() / "lighting.json";
  const SynthSetup setup(setup_options, plan);
  const Synthesizer& synthesizer = setup.synthesizer();
  const SynthOptions& synth = setup.options();
  const std::vector<int> frames = setup.Frames(options.frames, "--frames");
  const double setup_ms = total.ElapsedMs();

  PrepareOutputFolder(output_folder, options.output);
  if (synth.debug_layers) CreateFolder(options.output / "debug");
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress(fmt::format("synth {}", ToString(synth.mode)), static_cast<int64_t>(frames.size()),
                       progress_options);
  std::vector<FrameSynthStats> stats(frames.size());
  std::vector<cv::Mat> video(options.write_video ? frames.size() : 0);
  std::atomic<int> empty_frames{0};
  Timer frames_timer;
  setup.SynthesizeFrames(frames, [&](int64_t k, FrameSynthResult&& r) {
    const int t = frames[k];
    if (r.stats.silhouette_pixels == 0) ++empty_frames;
    const std::string name = fmt::format("frame_{:06d}.png", t);
    WriteEncoded(options.output / name, ComposeBgra(r));
    if (synth.debug_layers) {
      WriteEncoded(options.output / "debug" / fmt::format("sources_{:06d}.png", t), r.debug_sources);
      WriteEncoded(options.output / "debug" / fmt::format("holes_{:06d}.png", t), r.debug_holes);
      WriteEncoded(options.output / "debug" / fmt::format("ignored_{:06d}.png", t), r.debug_ignored);
    }
    if (options.write_video) video[k] = r.bgr;
    stats[k] = std::move(r.stats);
    progress.Advance();
  });
  progress.Finish();
  const double frames_ms = frames_timer.ElapsedMs();
  if (empty_frames > 0)
    VBC_LOG_WARN("{} target frame(s) show nothing of the actor (the camera does not see it): background only",
                 empty_frames.load());

  if (options.write_video) WriteMp4Atomically(options.output / "video.mp4", video, setup.query().fps);

  Json summary;
  summary[kWrittenByKey] = kSynthCommand;
  summary["frames"] = frames.size();
  summary["mode"] = ToString(synth.mode);
  summary["ms_per_frame"] = frames_ms / std::max<size_t>(1, frames.size());
  summary["setup_ms"] = setup_ms;
  summary["threads"] = options.threads;
  std::map<std::string, double> stage_ms;
  std::map<std::string, int64_t> filled;
  int64_t silhouette = 0, static_pixels = 0, static_edge = 0, holes = 0, ghosts = 0, hidden = 0, alternate_pixels = 0;
  int blended = 0, filtered = 0;
  for (const FrameSynthStats& s : stats) {
    filtered += s.filtered_pixels > 0;
    for (const auto& [k, v] : s.stage_ms) stage_ms[k] += v;
    for (const auto& [k, v] : s.filled_by) filled[k] += v;
    silhouette += s.silhouette_pixels;
    static_pixels += s.static_pixels;
    static_edge += s.static_edge_pixels;
    holes += s.hole_pixels;
    ghosts += s.ghost_pixels;
    hidden += s.hidden_pixels;
    blended += s.blended;
    alternate_pixels += s.alternate_pixels;
  }
  for (auto& [k, v] : stage_ms) v /= std::max<size_t>(1, frames.size());
  summary["stage_ms"] = stage_ms;  // per frame, summed over threads
  summary["holes"] = {{"silhouette_pixels", silhouette},
                      {"filled_by_source", filled},
                      {"static_pixels", static_pixels},
                      {"static_edge_pixels", static_edge},
                      {"unfilled_pixels", holes},
                      {"deghosted_source_pixels", ghosts},
                      {"surface_rejected_pixels", hidden},
                      {"alternate_pixels", alternate_pixels}};
  summary["color_fits"] = SummarizeColorFits(stats);
  summary["blended_frames"] = blended;
  summary["filtered_frames"] = filtered;  // temporal filter along the surface (full mode)
  summary["empty_frames"] = empty_frames.load();
  const Synthesizer::SourceCacheStats cache = synthesizer.source_cache_stats();
  summary["source_views"] = {{"loaded", cache.loads}, {"reused", cache.hits}, {"cached_mb", cache.used_mb}};
  summary["lighting"] = synthesizer.LightingSummary();
  summary["plan"] = fs::absolute(options.plan).string();
  summary["database"] = fs::absolute(db_folder).string();
  summary["options"] = synth.ToJson();
  summary["frame_range"] = options.frames;
  WriteJsonFile(options.output / "summary.json", summary);
  FinishOutputFolder(options.output);
  return summary;
}

}  // namespace vbc
