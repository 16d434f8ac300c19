#include "vbc/synthesis/synth_command.h"

#include <algorithm>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/database/image_store.h"
#include "vbc/synthesis/synth_setup.h"
#include "vbc/synthesis/synth_shards.h"
#include "vbc/synthesis/synth_summary.h"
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
  const fs::path output = options.shard.sharded() ? SynthShardFolder(options.output, options.shard) : options.output;
  const bool write_video = options.write_video && !options.shard.sharded();
  CheckOutputFolder(output_folder, output);
  SynthSetupOptions setup_options = SetupOptions(options);
  // The lighting cache: beside the plan, or in the database when asked (--cache-lighting).
  setup_options.synth.relight.cache_file =
      options.cache_lighting ? db_folder / "lighting.json" : fs::absolute(options.plan).parent_path() / "lighting.json";
  const SynthSetup setup(setup_options, plan);
  const Synthesizer& synthesizer = setup.synthesizer();
  const SynthOptions& synth = setup.options();
  const std::vector<int> all_frames = setup.Frames(options.frames, "--frames");
  const std::vector<int> frames = options.shard.sharded() ? FrameBlock(all_frames, options.shard) : all_frames;
  const double setup_ms = total.ElapsedMs();

  PrepareOutputFolder(output_folder, output);
  if (synth.debug_layers) CreateFolder(output / "debug");
  ProgressOptions progress_options;
  progress_options.quiet = options.quiet;
  ProgressBar progress(fmt::format("synth {}", ToString(synth.mode)), static_cast<int64_t>(frames.size()),
                       progress_options);
  std::vector<FrameSynthStats> stats(frames.size());
  std::vector<cv::Mat> video(write_video ? frames.size() : 0);
  std::atomic<int> empty_frames{0};
  Timer frames_timer;
  setup.SynthesizeFrames(frames, [&](int64_t k, FrameSynthResult&& r) {
    const int t = frames[k];
    if (r.stats.silhouette_pixels == 0) ++empty_frames;
    const std::string name = fmt::format("frame_{:06d}.png", t);
    WriteEncoded(output / name, ComposeBgra(r));
    if (synth.debug_layers) {
      WriteEncoded(output / "debug" / fmt::format("sources_{:06d}.png", t), r.debug_sources);
      WriteEncoded(output / "debug" / fmt::format("holes_{:06d}.png", t), r.debug_holes);
      WriteEncoded(output / "debug" / fmt::format("ignored_{:06d}.png", t), r.debug_ignored);
    }
    if (write_video) video[k] = r.bgr;
    stats[k] = std::move(r.stats);
    progress.Advance();
  });
  progress.Finish();
  const double frames_ms = frames_timer.ElapsedMs();
  if (empty_frames > 0)
    VBC_LOG_WARN("{} target frame(s) show nothing of the actor (the camera does not see it): background only",
                 empty_frames.load());

  if (write_video) WriteMp4Atomically(output / "video.mp4", video, setup.query().fps);

  Json summary;
  summary[kWrittenByKey] = kSynthCommand;
  summary["frames"] = frames.size();
  summary["mode"] = ToString(synth.mode);
  summary["ms_per_frame"] = frames_ms / std::max<size_t>(1, frames.size());
  summary["setup_ms"] = setup_ms;
  summary["threads"] = options.threads;
  summary.update(SummarizeFrameStats(stats));
  const Synthesizer::SourceCacheStats cache = synthesizer.source_cache_stats();
  summary["source_views"] = {{"loaded", cache.loads}, {"reused", cache.hits}, {"cached_mb", cache.used_mb}};
  summary["lighting"] = synthesizer.LightingSummary();
  summary["plan"] = fs::absolute(options.plan).string();
  summary["database"] = fs::absolute(db_folder).string();
  summary["options"] = synth.ToJson();
  summary["frame_range"] = options.frames;
  if (options.shard.sharded()) {
    summary["shard"] = {{"index", options.shard.index}, {"count", options.shard.count}, {"frames", frames},
                        {"all_frames", all_frames.size()}, {"fps", setup.query().fps}};
    Json per_frame = Json::array();
    for (const FrameSynthStats& s : stats) per_frame.push_back(FrameStatsToJson(s));
    WriteJsonFile(output / kFrameStatsFileName, per_frame);
  }
  WriteJsonFile(output / "summary.json", summary);
  FinishOutputFolder(output);
  return summary;
}

}  // namespace vbc
