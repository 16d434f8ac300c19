#include "vbc/synthesis/synth_command.h"

#include <fmt/ranges.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "vbc/actor/actor_gltf.h"
#include "vbc/database/image_store.h"
#include "vbc/database/plate_files.h"
#include "vbc/motion/resample.h"
#include "vbc/retrieval/plan_io.h"
#include "vbc/retrieval/retrieve.h"
#include "vbc/util/atomic_file.h"
#include "vbc/util/exception.h"
#include "vbc/util/logging.h"
#include "vbc/util/output_folder.h"
#include "vbc/util/parallel.h"
#include "vbc/util/paths.h"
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
// The background plate of target frame t (empty = the options' colour).
class Background {
 public:
  Background(const std::string& spec, cv::Size size, SynthOptions* options) : size_(size) {
    if (spec.empty()) return;
    if (spec[0] == '#') {
      unsigned r = 0, g = 0, b = 0;
      if (spec.size() != 7 || std::sscanf(spec.c_str(), "#%02x%02x%02x", &r, &g, &b) != 3)
        VBC_THROW_INPUT("--background '{}': a colour is #rrggbb", spec);
      options->scene.background_color = cv::Vec3b(b, g, r);
      return;
    }
    if (fs::is_directory(spec)) {
      folder_ = spec;
      return;
    }
    if (!fs::exists(spec)) VBC_THROW_INPUT("--background '{}': no such image, folder or #rrggbb colour", spec);
    image_ = cv::imread(spec, cv::IMREAD_COLOR);
    if (image_.empty()) throw InputError(spec, "", "cannot decode the background image");
    if (image_.size() != size)
      throw InputError(spec, "", fmt::format("background is {}x{}, the target frames {}x{}", image_.cols,
                                             image_.rows, size.width, size.height));
  }
  // InputError naming the missing plates of a folder among `frames` (before any work is done).
  void CheckFolder(const std::vector<int>& frames) const {
    if (folder_.empty()) return;
    std::vector<std::string> missing;
    for (int t : frames) {
      const fs::path file = folder_ / fmt::format("frame_{:06d}.png", t);
      if (!fs::is_regular_file(file)) missing.push_back(file.filename().string());
    }
    if (missing.empty()) return;
    const size_t shown = std::min<size_t>(missing.size(), 5);
    throw InputError(folder_.string(), "",
                     fmt::format("{} background plate(s) missing for the frames to render: {}{}", missing.size(),
                                 fmt::join(missing.begin(), missing.begin() + shown, ", "),
                                 missing.size() > shown ? ", ..." : ""));
  }
  cv::Mat At(int t) const {
    if (!folder_.empty()) {
      const fs::path file = folder_ / fmt::format("frame_{:06d}.png", t);
      cv::Mat m = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (m.empty()) throw InputError(file.string(), "", "missing or undecodable background plate");
      if (m.size() != size_)
        throw InputError(file.string(), "", fmt::format("background is {}x{}, the target frames {}x{}", m.cols,
                                                        m.rows, size_.width, size_.height));
      return m;
    }
    return image_;
  }

 private:
  cv::Size size_;
  fs::path folder_;
  cv::Mat image_;
};

// The main light `vbc db segment` estimated from the database's shadows (its segmentation
// records), when it did.
struct MainLight {
  Vec3d to_light;
  double floor_y = 0;
};
std::optional<MainLight> EstimatedMainLight(const Database& database) {
  for (const auto& [id, record] : database.Segmentations()) {
    if (!record.contains("main_light") || !record["main_light"].contains("direction")) continue;
    const Json& d = record["main_light"]["direction"];
    if (!d.is_array() || d.size() != 3) continue;
    const Vec3d v(d[0].get<double>(), d[1].get<double>(), d[2].get<double>());
    const double floor_y = record["main_light"].value("floor_y", 0.0);
    if (v.allFinite() && v.y() > 0.1 * v.norm() && std::isfinite(floor_y)) return MainLight{v.normalized(), floor_y};
  }
  return std::nullopt;
}

constexpr const char* kSynthCommand = "vbc synth";

// The plan's path field `key` (a string; relative ones against the plan's folder); empty when absent.
fs::path PlanPath(const Json& plan, const char* key, const fs::path& plan_file) {
  if (!plan.contains(key) || plan[key].is_null()) return {};
  if (!plan[key].is_string())
    throw InputError(plan_file.string(), fmt::format("field '{}'", key), "expected a path (string)");
  return PathFromFile(plan_file, plan[key].get<std::string>());
}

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

}  // namespace

void CheckSynthOutput(const SynthCommandOptions& options, const fs::path& db_folder) {
  CheckOutputFolder(SynthOutputFolder(options, db_folder), options.output);
}

Json RunSynth(const SynthCommandOptions& options) {
  options.synth.Check();
  ThreadLimit limit(options.threads);
  Timer total;
  const Json plan = ReadPlanJson(options.plan);
  const fs::path plan_database = PlanPath(plan, "database", options.plan);
  const fs::path db_folder = options.database.empty() ? plan_database : options.database;
  if (db_folder.empty()) throw InputError(options.plan.string(), "", "names no database; pass --db");
  const Database database = Database::Open(db_folder, /*read_only=*/true);
  if (!options.database.empty() && !plan_database.empty() &&
      fs::weakly_canonical(plan_database) != fs::weakly_canonical(options.database))
    VBC_LOG_WARN("{}: made for database {}, synthesizing from {}", options.plan.string(), plan_database.string(),
                 options.database.string());
  const OutputFolderOptions output_folder = SynthOutputFolder(options, db_folder);
  CheckOutputFolder(output_folder, options.output);
  const Actor actor = LoadDatabaseActor(database, options.actor);
  const fs::path query_file = PlanPath(plan, "query", options.plan);
  if (query_file.empty()) throw InputError(options.plan.string(), "", "names no query (field 'query')");
  const Query query = ReadQuery(query_file);
  const QueryEvaluation evaluation = EvaluateQuery(query, actor, query_file.parent_path());

  SynthOptions synth = options.synth;
  synth.relight.cache_file = options.cache_lighting ? db_folder / "lighting.json"
                                                    : fs::absolute(options.plan).parent_path() / "lighting.json";
  if (!options.shadow_light_given) {
    if (const std::optional<MainLight> light = EstimatedMainLight(database)) {
      synth.scene.light_dir = light->to_light;
      synth.scene.floor_y = light->floor_y;
      VBC_LOG_INFO("{}: the main light estimated from its shadows, toward ({:.3f}, {:.3f}, {:.3f}), floor at y = {:.3f} m",
                   db_folder.string(), light->to_light.x(), light->to_light.y(), light->to_light.z(), light->floor_y);
    }
  }
  if (options.background.empty() && !options.background_color_given) {
    if (const std::optional<cv::Vec3b> colour = BackgroundColour(database)) {
      synth.scene.background_color = *colour;
      VBC_LOG_INFO("{}: backdrop colour from its background (BGR {}, {}, {}); --background sets one", db_folder.string(),
                   (*colour)[0], (*colour)[1], (*colour)[2]);
    }
  }
  Background background(options.background, cv::Size(query.width, query.height), &synth);
  const Synthesizer synthesizer(synth, database, actor, plan, evaluation, query_file, options.plan.string());
  const int n = synthesizer.num_frames();
  std::vector<int> frames;
  if (options.frames.empty()) {
    for (int i = 0; i < n; ++i) frames.push_back(i);
  } else {
    frames = FrameIndices(ParseFrameRange(options.frames, "--frames"), n, "the plan");
  }
  background.CheckFolder(synthesizer.FramesNeeded(frames));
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
  synthesizer.SynthesizeFrames(frames, [&](int t) { return background.At(t); }, [&](int64_t k, FrameSynthResult&& r) {
    const int t = frames[k];
    if (r.stats.silhouette_pixels == 0) ++empty_frames;
    cv::Mat rgba;
    cv::cvtColor(r.bgr, rgba, cv::COLOR_BGR2BGRA);
    std::vector<cv::Mat> channels;
    cv::split(rgba, channels);
    channels[3] = r.alpha;
    cv::merge(channels, rgba);
    const std::string name = fmt::format("frame_{:06d}.png", t);
    WriteEncoded(options.output / name, rgba);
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

  if (options.write_video) WriteMp4Atomically(options.output / "video.mp4", video, query.fps);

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
